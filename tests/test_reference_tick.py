"""An independent NumPy reference of one ASMC tick and one CAC tick, written
from the paper's equations (EQUATIONS.md) with MuJoCo for the kinematics and
a literal hierarchy (7)–(8) — it does not call the extension for anything but
the tick under test. The Rust ticks must match it to 1e-10 over 200 random
states and over sequences of ticks (gain adaptation, switching rows).

The documented choices of asmc-core are followed: the wrench is the
environment's on the tool, so level 1 is A₁ = −[K H] Jn (the sign note of
eq. 34); W̄ adapts (pseudo-code lines 9–10, erratum applied); level 2 has
zero error on z, α, β; its errors are bounded (5 cm, 0.5 rad).
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import pytest

import asmc
from asmc.sim import arms

import mujoco_reference as ref

TOL = 1e-9  # absolute tolerance on singular values, as asmc's default
#: S of eq. (45): rows 1–3 as printed, rows 4–6 as asmc fixed them (its
#: `JACOBIAN_ERROR_SIGNS`, EQUATIONS.md note to (45)).
S_45 = np.array(
    [
        [-1, -1, -1, 1, 1, -1, -1],
        [-1, 1, 1, -1, 1, 1, 1],
        [1, -1, -1, 1, -1, -1, 1],
        [1, 1, -1, -1, 1, 1, -1],
        [-1, 1, -1, 1, 1, -1, 1],
        [1, 1, 1, -1, -1, 1, -1],
    ],
    dtype=float,
)
#: Rows 4–6 of S as the print's extraction reads, in order: the runs
#: `1 1 1 −1 1 −1`, `1 1 −1 1 1 −1`, `1 1 1 −1`, `1 1 1 −1` (20 signs for 21
#: places); row 6 takes seven of the last eight, the leftover −1 ends row 4
#: (draw 1) or row 5 (draw 2), the other row's last sign +1.
PRINT_ROWS = {
    1: [[1, 1, 1, -1, 1, -1, -1], [1, 1, -1, 1, 1, -1, 1], [1, 1, 1, -1, 1, 1, 1]],
    2: [[1, 1, 1, -1, 1, -1, 1], [1, 1, -1, 1, 1, -1, -1], [1, 1, 1, -1, 1, 1, 1]],
}
MASK = (1 << 64) - 1


def s_45(draw: int) -> np.ndarray:
    """S of eq. (45) drawn way `draw` (config key `jacobian_error_signs`):
    0 asmc's, 1–2 the print's reading, ≥ 3 rows 4–6 from SplitMix64 seeded
    with `draw` (its top bit: 1 → +1), written here from Steele, Lea & Flood."""
    s = S_45.copy()
    if draw in PRINT_ROWS:
        s[3:] = PRINT_ROWS[draw]
    elif draw >= 3:
        state = draw
        for i in range(3, 6):
            for j in range(7):
                state = (state + 0x9E3779B97F4A7C15) & MASK
                z = state
                z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
                z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
                z ^= z >> 31
                s[i, j] = 1.0 if z >> 63 else -1.0
    return s


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def wrap_pose(d):
    d = d.copy()
    d[3:] = -wrap(-d[3:])  # (−π, π]
    return d


def pinv(a, rcond=None):
    """With `rcond` (the config's `relative_tolerance`), singular values up
    to ``rcond · σ_max`` are dropped too, as ``np.linalg.pinv(a, rcond)``."""
    u, s, vt = np.linalg.svd(a, full_matrices=False)
    keep = s > max(TOL, (rcond or 0.0) * (s.max() if s.size else 0.0))
    return (vt[keep].T / s[keep]) @ u[:, keep].T


def hierarchy(tasks, rcond=None):
    """Eqs. (7)–(8), literally."""
    n = tasks[0][0].shape[1]
    qdd, proj = np.zeros(n), np.eye(n)
    for a, b in tasks:
        an = a @ proj
        an_pinv = pinv(an, rcond)
        qdd = qdd + an_pinv @ (b - a @ qdd)
        proj = proj @ (np.eye(n) - an_pinv @ an)
    return qdd


def m_rpy(al, be):
    """M(α, β) of eq. (4): ω = M [α̇ β̇ γ̇]."""
    return np.array(
        [
            [1, 0, np.sin(be)],
            [0, np.cos(al), -np.sin(al) * np.cos(be)],
            [0, np.sin(al), np.cos(al) * np.cos(be)],
        ]
    )


def dm_rpy(al, be, ald, bed):
    """dM/dt for rates α̇, β̇."""
    da = np.array([[0, 0, 0], [0, -np.sin(al), -np.cos(al) * np.cos(be)], [0, np.cos(al), -np.sin(al) * np.cos(be)]])
    db = np.array([[0, 0, np.cos(be)], [0, 0, np.sin(al) * np.sin(be)], [0, 0, -np.cos(al) * np.sin(be)]])
    return da * ald + db * bed


class Kin:
    """What one tick needs from MuJoCo."""

    def __init__(self, model, data, site, q, qd):
        k = ref.site_kinematics(model, data, site, q, qd)
        r = k["R"]
        self.r = r
        self.j0 = np.vstack([k["Jv"], k["Jw"]])
        blk = np.zeros((6, 6))
        blk[:3, :3] = blk[3:, 3:] = r.T
        self.jn = blk @ self.j0
        al = np.arctan2(-r[1, 2], r[2, 2])
        be = np.arctan2(r[0, 2], np.hypot(r[0, 0], r[0, 1]))
        ga = np.arctan2(-r[0, 1], r[0, 0])
        self.p = np.concatenate([k["p"], [al, be, ga]])
        self.m = m_rpy(al, be)
        self.m_inv = np.linalg.inv(self.m)
        lmap = np.eye(6)
        lmap[3:, 3:] = self.m_inv
        self.j = lmap @ self.j0  # J = L R Jn
        twist = self.j0 @ qd
        self.v, self.w = twist[:3], twist[3:]
        a = k["Jdqd"]  # J̇₀ q̇ from mj_jacDot
        # J̇n q̇ = d/dt(Rᵀ J₀) q̇ = Rᵀ J̇₀ q̇ + Ṙᵀ J₀ q̇, with Ṙ = [ω]× R.
        self.jdn_qd = np.concatenate([r.T @ (a[:3] - np.cross(self.w, self.v)), r.T @ a[3:]])
        rates = self.m_inv @ self.w
        m_inv_dot = -self.m_inv @ dm_rpy(al, be, rates[0], rates[1]) @ self.m_inv
        self.dlr_jn_qd = np.concatenate([np.cross(self.w, self.v), m_inv_dot @ self.w])

    def to_tool(self, x):
        """(L R)⁻¹ x = blkdiag(Rᵀ, Rᵀ M) x."""
        return np.concatenate([self.r.T @ x[:3], self.r.T @ (self.m @ x[3:])])

    def with_jacobian_error(self, je, s=S_45):
        """The controllers' view under eq. (45): Jn,e = Jn + je S ∘ |Jn| in
        place of Jn, and J = L R Jn,e (4); J̇n q̇ and the state stay true."""
        out = copy.copy(self)
        out.jn = self.jn + je * s[:, : self.jn.shape[1]] * np.abs(self.jn)  # 6 joints: S's first 6 columns
        blk = np.zeros((6, 6))
        blk[:3, :3] = blk[3:, 3:] = self.r
        lmap = np.eye(6)
        lmap[3:, 3:] = self.m_inv
        out.j = lmap @ blk @ out.jn
        return out


class NumpyAsmc:
    def __init__(self, cfg):
        self.c = cfg
        self.w = np.array(cfg["weights"], dtype=float)
        self.w0 = self.w.copy()
        self.prev = None

    def step(self, kin, q, qd, f, p_ref, velocity=None, acceleration=None):
        c = self.c
        ts, k = c["ts"], np.array(c["targets"]["k"])
        if self.prev is None:
            self.prev = {"p_ref": p_ref, "pd_ref": np.zeros(6), "f": f, "phi": None}
        pv = self.prev
        if velocity is None:
            pd_ref = wrap_pose(p_ref - pv["p_ref"]) / ts  # line 4
            pdd_ref = (pd_ref - pv["pd_ref"]) / ts  # line 5
        else:  # a trajectory: given feed-forward
            pd_ref, pdd_ref = velocity, acceleration
        f_dot = (f - pv["f"]) / ts  # line 6
        t = c["targets"]
        sigma = np.array([f[2] - t["fz_ref"], f[3], f[4], abs(f[0]) - t["fx_max"], abs(f[1]) - t["fy_max"]])
        sigma_dot = np.array([f_dot[2], f_dot[3], f_dot[4], np.sign(f[0]) * f_dot[0], np.sign(f[1]) * f_dot[1]])
        phi = sigma + k * sigma_dot  # lines 7–8
        mu = np.array([g["mu"] for g in c["gain_modes"]])
        leak = np.array([g.get("leak", 0.0) for g in c["gain_modes"]])  # λ, toward W̄(0) (not in the paper)
        if pv["phi"] is not None:  # lines 9–10
            prev = pv["phi"]
            s_eq = np.sign(phi[:3]) * np.sign(prev[:3])
            f_asg = np.where((prev[3:] > 0) & (phi[3:] > 0), 1.0, np.where((prev[3:] > 0) & (phi[3:] < 0), -1.0, 0.0))
            self.w = np.abs(self.w + ts * mu * np.concatenate([s_eq, f_asg]) - ts * leak * (self.w - self.w0))
            bound = np.array([np.inf if m is None else m for m in c["max_weights"]])
            self.w = np.minimum(self.w, bound)  # the library's bound (not in the paper)
        # Level 1, (34) with the sign of the environment-on-tool wrench.
        rows = [2, 3, 4, 0, 1]
        h = np.zeros((5, 6))
        for i, axis in enumerate(rows):
            h[i, axis] = 1.0 if i < 3 else np.sign(f[axis])
        active = np.array([True, True, True, phi[3] > 0, phi[4] > 0])
        scale = np.array(c.get("level1_scale", [1.0] * 5))  # the authors' units (not in the paper)
        a1 = -((scale * k)[:, None] * h) @ kin.jn
        switch = np.concatenate([np.sign(phi[:3]), (phi[3:] > 0).astype(float)])
        b1 = -self.reaching_floor(kin, qd, f, phi) * switch * c["u_plus"]
        a1[~active] = 0.0
        b1[~active] = 0.0
        # Level 2, (37); z, α, β with zero error, or left out ("masked").
        tr = c["tracking"]
        e = wrap_pose(p_ref - kin.p)
        e_dot = pd_ref - kin.j @ qd
        pdd = pdd_ref.copy()
        for i in (2, 3, 4):
            e[i] = e_dot[i] = pdd[i] = 0.0
        n = np.linalg.norm(e[:3])
        if n > tr["max_position_error"]:
            e[:3] *= tr["max_position_error"] / n
        e[3:] = np.clip(e[3:], -tr["max_angle_error"], tr["max_angle_error"])
        b2 = pdd + tr["kv"] * e_dot + tr["kp"] * e + np.sign(e_dot + tr["kp"] / tr["kv"] * e) * tr["u_plus"]
        level2 = [0, 1, 5] if tr["normal_rows"] == "masked" else list(range(6))
        # Level 3, (38).
        po = c["posture"]
        b3 = -po["kv"] * qd + po["kp"] * (np.array(po["q0"]) - q)
        stored_p_ref = p_ref.copy()
        if tr["normal_rows"] != "masked":
            for i in (2, 3, 4):
                stored_p_ref[i] = kin.p[i]
        self.prev = {"p_ref": stored_p_ref, "pd_ref": pd_ref, "f": f, "phi": phi}
        return hierarchy([(a1, b1), (kin.j[level2], b2[level2]), (np.eye(len(q)), b3)], c.get("relative_tolerance"))

    def reaching_floor(self, kin, qd, f, phi):
        """The weights in b₁: W̄, with the reaching floor (not in the paper;
        docs/lateral-force-bound.md) on an active lateral row: it yields at
        least at margin · ḋ + φ / (k T), ḋ the tool's speed into the obstacle."""
        c, w = self.c, self.w.copy()
        if c.get("reaching_floor") is None or c["u_plus"] <= 0:
            return w
        v = kin.jn @ qd  # the tool's twist, tool axes
        for row, axis in ((3, 0), (4, 1)):
            if phi[row] > 0:
                into = -np.sign(f[axis]) * v[axis]
                speed = c["reaching_floor"] * max(into, 0.0) + phi[row] / (c["reaching_stiffness"] * c["reaching_time"])
                # a row of A₁ scaled by c moves at W̄ u⁺ / c
                w[row] = max(w[row], c.get("level1_scale", [1.0] * 5)[row] * speed / c["u_plus"])
        return w


class NumpyAdmittance:
    def __init__(self, cfg):
        self.c = cfg
        self.prev = None

    def step(self, kin, q, qd, f, p_ref, velocity=None, acceleration=None):
        c = self.c
        ts = c["ts"]
        if self.prev is None:
            self.prev = (p_ref, np.zeros(6))
        if velocity is None:
            pd_ref = wrap_pose(p_ref - self.prev[0]) / ts
            pdd_ref = (pd_ref - self.prev[1]) / ts
        else:
            pd_ref, pdd_ref = velocity, acceleration
        self.prev = (p_ref, pd_ref)
        md, cd, kd = (np.array(c[x]) for x in ("md", "cd", "kd"))
        e_n = kin.to_tool(wrap_pose(p_ref - kin.p))  # (39)
        pd_n = kin.to_tool(pd_ref)  # (41)
        pdd_n = kin.to_tool(pdd_ref - kin.dlr_jn_qd)  # (42)
        pd_n[2:5] = pdd_n[2:5] = 0.0
        delta_f = f - np.array([0, 0, c["fz_ref"], 0, 0, 0])  # (43)
        b1 = delta_f + kd * e_n - cd * (kin.jn @ qd) - md * kin.jdn_qd + cd * pd_n + md * pdd_n  # (44)
        a1 = md[:, None] * kin.jn
        po = c["posture"]
        b3 = -po["kv"] * qd + po["kp"] * (np.array(po["q0"]) - q)
        return hierarchy([(a1, b1), (np.eye(len(q)), b3)], c.get("relative_tolerance"))


#: The arms the reference runs on: the paper's 7-joint Sawyer and a 6-joint
#: UR5e (the other arms' kinematics are checked in test_sim_arms.py).
ARMS = ("sawyer", "ur5e")


@pytest.fixture(scope="module", params=ARMS)
def world(request):
    arm = arms.load(request.param)
    model, site = ref.load_model(arm.urdf)
    chain = arm.chain()
    HOMES[chain.dof] = np.array(arm.home)
    return model, mujoco.MjData(model), site, chain


#: Each joint count's home posture (set by the `world` in use).
HOMES: dict[int, np.ndarray] = {}


def random_tick(rng, q0, kin_fn):
    q = q0 + rng.uniform(-0.3, 0.3, len(q0))
    qd = rng.uniform(-0.3, 0.3, len(q0))
    f = np.array([rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-30, -2), *rng.uniform(-0.5, 0.5, 3)])
    kin = kin_fn(q, qd)
    p_ref = kin.p + np.concatenate([rng.uniform(-0.02, 0.02, 3), rng.uniform(-0.1, 0.1, 3)])
    return q, qd, f, p_ref, kin


def config_for(controller, chain):
    """The sawyer preset in contact, with ("asmc-floor") or without the
    reaching floor, the same with level 1 in the authors' units and the
    floor ("asmc-authors": `level1_scale`), or the CAC's paper preset
    ("admittance"; "admittance-rcond" with the relative tolerance 0.05 of
    the hierarchy), with the chain's home posture."""
    if not controller.startswith("asmc"):
        cfg = asmc.AdmittanceConfig.paper()
        cfg["posture.q0"] = list(HOMES[chain.dof])
        if controller == "admittance-rcond":
            cfg["relative_tolerance"] = 0.05
        return cfg
    cfg = asmc.AsmcConfig.sawyer()
    cfg["posture.q0"] = list(HOMES[chain.dof])
    cfg["approach.enabled"] = False
    cfg["reaching_floor"] = 1.5 if controller in FLOORED else None
    if controller == "asmc-authors":
        cfg["level1_scale"] = [2.0, 15.0, 15.0, 4.0, 4.0]
    return cfg


#: The variants with the reaching floor on.
FLOORED = ("asmc-floor", "asmc-authors")


def assert_close(rust, numpy, what):
    scale = max(1.0, np.linalg.norm(numpy))
    err = np.linalg.norm(rust - numpy)
    assert err <= 1e-10 * scale, f"{what}: |Δq̈| = {err:.3e} (|q̈| = {scale:.3g})"


@pytest.mark.parametrize("controller", ["asmc", "asmc-floor", "asmc-authors", "admittance", "admittance-rcond"])
def test_one_tick_matches_the_numpy_reference(world, controller):
    model, data, site, chain = world
    rng = np.random.default_rng(11)
    cfg = config_for(controller, chain)
    d = cfg.to_dict()
    q0 = np.array(d["posture"]["q0"])
    truncated = 0
    for i in range(200):
        q, qd, f, p_ref, kin = random_tick(rng, q0, lambda q, qd: Kin(model, data, site, q, qd))
        if controller.startswith("asmc"):
            rust, _ = asmc.Asmc(chain, cfg).step(q, qd, f, p_ref)
            numpy = NumpyAsmc(d).step(kin, q, qd, f, p_ref)
        else:
            rust, _ = asmc.Admittance(chain, cfg).step(q, qd, f, p_ref)
            numpy = NumpyAdmittance(d).step(kin, q, qd, f, p_ref)
        assert_close(rust, numpy, f"{controller} state {i}")
        if controller == "admittance-rcond":
            s = np.linalg.svd(np.array(d["md"])[:, None] * kin.jn, compute_uv=False)
            truncated += int(s.min() <= 0.05 * s.max())
    if controller == "admittance-rcond":
        assert truncated > 10, f"the relative tolerance dropped a direction in only {truncated} of 200 states"


@pytest.mark.parametrize("controller", ["asmc", "asmc-floor", "asmc-authors", "admittance", "admittance-rcond"])
def test_sequences_of_ticks_match_the_numpy_reference(world, controller):
    """20 runs of 15 ticks: histories, rate terms, weight adaptation and
    inequality rows switching on and off (with the reaching floor too)."""
    model, data, site, chain = world
    rng = np.random.default_rng(12)
    smc = controller.startswith("asmc")
    cfg = config_for(controller, chain)
    if smc:
        # adapt visibly, and leak visibly on z, α, β
        leaky = {"mode": "adaptive", "mu": 0.5, "window": 1, "leak": 3.0}
        cfg["gain_modes"] = [leaky] * 3 + [{"mode": "adaptive", "mu": 0.5, "window": 1}] * 2
    cfg["safety.max_active_work"] = None  # random forces are no passive contact
    d = cfg.to_dict()
    q0 = np.array(d["posture"]["q0"])
    switched = floored = 0
    for run in range(20):
        rust_ctl = asmc.Asmc(chain, cfg) if smc else asmc.Admittance(chain, cfg)
        np_ctl = NumpyAsmc(d) if smc else NumpyAdmittance(d)
        q = q0 + rng.uniform(-0.2, 0.2, len(q0))
        qd = rng.uniform(-0.2, 0.2, len(q0))
        p_ref = Kin(model, data, site, q, qd).p
        f = np.array([0.0, 0.0, -15.0, 0.0, 0.0, 0.0])
        for tick in range(15):
            kin = Kin(model, data, site, q, qd)
            f = f + np.concatenate([rng.uniform(-6, 6, 2), rng.uniform(-3, 3, 1), rng.uniform(-0.1, 0.1, 3)])
            f[2] = min(f[2], -1.0)
            p_ref = p_ref + np.concatenate([rng.uniform(-0.002, 0.002, 3), rng.uniform(-0.01, 0.01, 3)])
            rust, diag = rust_ctl.step(q, qd, f, p_ref)
            numpy = np_ctl.step(kin, q, qd, f, p_ref)
            assert_close(rust, numpy, f"{controller} run {run} tick {tick}")
            if smc:
                np.testing.assert_allclose(diag.weights, np_ctl.w, rtol=0, atol=1e-12)
                switched += int(any(diag.active[3:]))
                floored += int(np.any(diag.gains[3:] > np_ctl.w[3:] * d["u_plus"] + 1e-12))
            qd = qd + rust * 0.02
            q = q + qd * 0.02
    if smc:
        assert switched > 20, f"inequality rows were active in only {switched} ticks"
        assert (floored > 10) == (controller in FLOORED), f"the floor raised the gain in {floored} ticks"


@pytest.mark.parametrize("controller", ["asmc", "asmc-floor", "admittance"])
def test_a_jacobian_error_changes_the_jacobians_the_controller_uses(world, controller):
    """§7.4: with `jacobian_error = je` the tick matches the reference built
    on Jn,e of eq. (45) (level 1, level 2's J, the floor's tool speed; the
    CAC's Md Jn and Cd Jn q̇), and not the one built on the true Jn."""
    model, data, site, chain = world
    rng = np.random.default_rng(13)
    cfg = config_for(controller, chain)
    cfg["jacobian_error"] = 0.15
    d = cfg.to_dict()
    reference = NumpyAsmc if controller.startswith("asmc") else NumpyAdmittance
    q0 = np.array(d["posture"]["q0"])
    for i in range(50):
        q, qd, f, p_ref, kin = random_tick(rng, q0, lambda q, qd: Kin(model, data, site, q, qd))
        ctl = asmc.Asmc(chain, cfg) if controller.startswith("asmc") else asmc.Admittance(chain, cfg)
        rust, _ = ctl.step(q, qd, f, p_ref)
        assert_close(rust, reference(d).step(kin.with_jacobian_error(0.15), q, qd, f, p_ref), f"{controller} state {i}")
        unaware = reference(d).step(kin, q, qd, f, p_ref)
        assert np.linalg.norm(rust - unaware) > 1e-3 * max(1.0, np.linalg.norm(unaware)), f"state {i}: je ignored"


@pytest.mark.parametrize("draw", [1, 2, 5, 1000])
@pytest.mark.parametrize("controller", ["asmc", "admittance"])
def test_the_jacobian_error_takes_s_drawn_other_ways(world, controller, draw):
    """§7.4, S's illegible rows 4–6 (`jacobian_error_signs`): the tick
    matches the reference built on S read from the print (draws 1, 2) or
    drawn at random (SplitMix64, written here again), and not on asmc's S."""
    model, data, site, chain = world
    rng = np.random.default_rng(29)
    cfg = config_for(controller, chain)
    cfg["jacobian_error"] = 0.15
    cfg["jacobian_error_signs"] = draw
    d = cfg.to_dict()
    assert d["jacobian_error_signs"] == draw
    reference = NumpyAsmc if controller.startswith("asmc") else NumpyAdmittance
    q0 = np.array(d["posture"]["q0"])
    s = s_45(draw)
    assert (s[3:] != S_45[3:]).any()
    for i in range(20):
        q, qd, f, p_ref, kin = random_tick(rng, q0, lambda q, qd: Kin(model, data, site, q, qd))
        ctl = asmc.Asmc(chain, cfg) if controller == "asmc" else asmc.Admittance(chain, cfg)
        rust, _ = ctl.step(q, qd, f, p_ref)
        drawn = reference(d).step(kin.with_jacobian_error(0.15, s), q, qd, f, p_ref)
        assert_close(rust, drawn, f"draw {draw}, state {i}")
        ours = reference(d).step(kin.with_jacobian_error(0.15), q, qd, f, p_ref)
        assert np.linalg.norm(rust - ours) > 1e-6 * max(1.0, np.linalg.norm(ours)), f"state {i}: the draw ignored"


def test_a_bad_draw_of_s_is_refused_with_the_key_named():
    cfg = asmc.AsmcConfig.sawyer()
    for bad in (-1, 2.5, 2**32):
        with pytest.raises((ValueError, TypeError, OverflowError), match="jacobian_error_signs"):
            cfg["jacobian_error_signs"] = bad


@pytest.mark.parametrize(
    ("controller", "normal_rows"),
    [("asmc", "zero_error"), ("asmc", "masked"), ("asmc-floor", "masked"), ("admittance", None)],
)
def test_feed_forward_bounded_errors_and_masked_rows_match_the_numpy_reference(world, controller, normal_rows):
    """Trajectory references (non-zero ṗref, p̈ref fed forward), pose errors
    beyond both bounds (1 cm, 0.05 rad: scaled and clamped), and level 2
    with or without the rows z, α, β, over sequences of ticks."""
    model, data, site, chain = world
    rng = np.random.default_rng(14)
    smc = controller.startswith("asmc")
    cfg = config_for(controller, chain)
    if smc:
        cfg["tracking.normal_rows"] = normal_rows
        cfg["tracking.max_position_error"] = 0.01
        cfg["tracking.max_angle_error"] = 0.05
    cfg["safety.max_active_work"] = None  # random forces are no passive contact
    d = cfg.to_dict()
    q0 = np.array(d["posture"]["q0"])
    clamped = 0
    for run in range(10):
        rust_ctl = asmc.Asmc(chain, cfg) if smc else asmc.Admittance(chain, cfg)
        np_ctl = NumpyAsmc(d) if smc else NumpyAdmittance(d)
        q = q0 + rng.uniform(-0.2, 0.2, len(q0))
        qd = rng.uniform(-0.2, 0.2, len(q0))
        f = np.array([0.0, 0.0, -15.0, 0.0, 0.0, 0.0])
        for tick in range(10):
            kin = Kin(model, data, site, q, qd)
            f = f + np.concatenate([rng.uniform(-6, 6, 2), rng.uniform(-3, 3, 1), rng.uniform(-0.1, 0.1, 3)])
            f[2] = min(f[2], -1.0)
            p_ref = kin.p + np.concatenate([rng.uniform(-0.03, 0.03, 3), rng.uniform(-0.2, 0.2, 3)])
            vel, acc = rng.uniform(-0.1, 0.1, 6), rng.uniform(-1.0, 1.0, 6)
            rust, diag = rust_ctl.step(q, qd, f, p_ref, vel, acc)
            numpy = np_ctl.step(kin, q, qd, f, p_ref, vel, acc)
            assert_close(rust, numpy, f"{controller} {normal_rows} run {run} tick {tick}")
            if smc:
                e = diag.pose_error
                assert np.linalg.norm(e[:3]) <= 0.01 + 1e-15 and np.all(np.abs(e[3:]) <= 0.05)
                assert np.all(e[2:5] == 0.0)  # level 1's rows, either way
                clamped += int(abs(e[5]) == 0.05)
            qd = qd + rust * 0.02
            q = q + qd * 0.02
    assert clamped > 10 or not smc, f"the angle clamp acted in only {clamped} ticks"


@pytest.mark.parametrize("controller", ["asmc", "admittance"])
def test_reset_starts_over(world, controller):
    """After `reset` a controller gives what a new one gives: history gone,
    weights back to their initial values, the approach phase again."""
    _, _, _, chain = world
    rng = np.random.default_rng(15)
    smc = controller == "asmc"
    cfg = asmc.AsmcConfig.sawyer() if smc else asmc.AdmittanceConfig.paper()
    cfg["posture.q0"] = list(HOMES[chain.dof])
    if smc:
        cfg["gain_modes"] = [{"mode": "adaptive", "mu": 0.5, "window": 1}] * 5
    make = (lambda: asmc.Asmc(chain, cfg)) if smc else (lambda: asmc.Admittance(chain, cfg))
    q0 = np.array(cfg.to_dict()["posture"]["q0"])
    ticks = [
        (
            q0 + rng.uniform(-0.1, 0.1, len(q0)),
            rng.uniform(-0.2, 0.2, len(q0)),
            np.array([*rng.uniform(-25, 25, 2), rng.uniform(-30, -16), 0.1, -0.1, 0.0]),
        )
        for _ in range(30)
    ]
    p = chain.kinematics(q0).pose_vector
    used = make()
    for q, qd, f in ticks:
        used.step(q, qd, f, p + rng.uniform(-0.01, 0.01, 6))
    if smc:
        assert used.phase == "contact"
        before = used.step(*ticks[0], p)[1].weights
        assert not np.allclose(before, cfg["weights"], rtol=0, atol=1e-6), "the weights never adapted"
    used.reset()
    fresh = make()
    if smc:
        assert used.phase == "approach"
    for q, qd, f in ticks[:5]:
        a, da = used.step(q, qd, f, p)
        b, db = fresh.step(q, qd, f, p)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(da.weights, db.weights)
