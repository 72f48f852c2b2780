"""Every configuration key of :class:`asmc.AsmcConfig` and
:class:`asmc.AdmittanceConfig`: its unit and what it does, with the paper's
equation, for Python readers (the Rust field docs of ``asmc-core`` say the
same for Rust ones). :func:`table` adds each preset's default;
``docs/config-keys.md`` is this table, written by ``scripts/docs``.

Example::

    import asmc
    from asmc.config_keys import table

    for row in table("asmc"):
        print(row["key"], row["unit"], row["sawyer"])
"""

from __future__ import annotations

from typing import Any

#: Keys both controllers have: the home posture (level 3) and the stops.
_SHARED = {
    "ts": ("s", "control period Ts"),
    "posture.kv": ("1/s", "level 3 velocity gain K3,v, eq. (38)"),
    "posture.kp": ("1/s²", "level 3 position gain K3,p, eq. (38)"),
    "posture.q0": ("rad", "home posture q0 (one per joint), eq. (38)"),
    "tolerance": ("—", "absolute tolerance on singular values in the hierarchy (7)–(8)"),
    "relative_tolerance": (
        "—",
        "also drop singular values ≤ this × σ_max of each level's block, as NumPy's pinv(rcond) (None: off;"
        " the authors' scripts: 0.01)",
    ),
    "jacobian_error": ("—", "relative Jacobian error je of eq. (45), for §7.4 (0: none; |je| < 1)"),
    "jacobian_error_signs": (
        "—",
        "which S of eq. (45), its rows 4–6 being illegible in the print: 0 asmc's, 1 and 2 the print read two ways,"
        " ≥ 3 drawn at random (seed)",
    ),
    "safety.max_normal_force": ("N", "stop beyond this |Fz| (Fault ForceLimit)"),
    "safety.max_lateral_force": ("N", "stop beyond this |Fx|, |Fy| (Fault ForceLimit)"),
    "safety.max_torque": ("N·m", "stop beyond this |Fα|, |Fβ|, |Fγ| (Fault ForceLimit)"),
    "safety.max_pull": ("N", "stop when Fz pulls beyond this (> 0): a surface only pushes (Fault Pull)"),
    "safety.min_singular_value": (
        "units of A₁",
        "stop when the active level-1 rows' smallest singular value falls below (Fault Singular, §4.6.2)",
    ),
    "safety.frozen_ticks": ("ticks", "stop after this many bit-identical wrenches in a row (Fault Frozen; 0: off)"),
    "safety.max_active_work": (
        "J",
        "stop when the contact does more work than this on the tool along tool x, y (a flipped Fx, Fy; Fault ActiveWork; None: off)",
    ),
    "safety.max_active_work_torque": ("J", "the same about tool x, y (a flipped Fα, Fβ; None: off)"),
    "safety.work_time": ("s", "forgetting time of the contact-work sums"),
    "safety.joint_limit_margin": (
        "rad or m",
        "stop this far inside a joint's URDF limits (Fault JointLimit; None: off)",
    ),
}

#: The ASMC's keys (§3–4).
ASMC = {
    "ts": _SHARED["ts"],
    "targets.fz_ref": (
        "N",
        "normal force reference Fz,ref (< 0: pressing; the wrench is the environment's on the tool), eq. (18)",
    ),
    "targets.fx_max": ("N", "lateral force bound Fx,max of the inequality |Fx| ≤ Fx,max, eq. (19)"),
    "targets.fy_max": ("N", "lateral force bound Fy,max, eq. (19)"),
    "targets.k": (
        "s",
        "rate constants K of φ = σ + K σ̇ per level-1 row (z, α, β, x, y), at most 100 s, eqs. (27)–(33)",
    ),
    "u_plus": ("m/s², rad/s²", "switching gain u⁺ of level 1, eq. (34)"),
    "weights": ("—", "initial weights W̄ per level-1 row (z, α, β, x, y); the effective gain is W̄ u⁺"),
    "level1_scale": (
        "—",
        "per-row factors c on level 1's rows of A₁ (z, α, β, x, y), b₁ unscaled: a row moves at W̄ u⁺ / c"
        " (1: eq. (34); authors: the authors' code's units, 2, 15, 15, 4, 4)",
    ),
    "max_weights": (
        "—",
        "upper bounds on the adaptive weights per row (None: unbounded, the paper's laws); sawyer: W̄z ≤ 1.0",
    ),
    "gain_modes": (
        "—",
        "per row {mode: adaptive, mu (1/s), window (ticks), leak (1/s, toward the initial weight; 0: the paper)}"
        " — ASG, eqs. (21)–(22) — or {mode: fixed} — FSG",
    ),
    "tracking.kv": ("1/s", "level 2 velocity gain KT,v, eq. (37)"),
    "tracking.kp": ("1/s²", "level 2 position gain KT,p, eq. (37)"),
    "tracking.u_plus": ("m/s², rad/s²", "level 2 switching gain u⁺T, eq. (37)"),
    "tracking.normal_rows": (
        "—",
        "level 2's z, α, β rows: zero_error (the paper's A₂ = J with zero error there) or masked",
    ),
    "tracking.max_position_error": ("m", "the position error fed to (37) is scaled down to this length"),
    "tracking.max_angle_error": ("rad", "each angle error fed to (37) is clamped to ± this"),
    "posture.kv": _SHARED["posture.kv"],
    "posture.kp": _SHARED["posture.kp"],
    "posture.q0": _SHARED["posture.q0"],
    "tolerance": _SHARED["tolerance"],
    "relative_tolerance": _SHARED["relative_tolerance"],
    "rate_filter_hz": ("Hz", "cut-off of a first-order low-pass on Ḟ (None: the paper's plain backward difference)"),
    "jacobian_error": _SHARED["jacobian_error"],
    "jacobian_error_signs": _SHARED["jacobian_error_signs"],
    "reaching_floor": (
        "—",
        "margin of the reaching floor on active lateral rows (not in the paper; None: the paper's law (22) alone), from condition (15)",
    ),
    "reaching_stiffness": ("N/m", "lateral contact stiffness the reaching floor assumes"),
    "reaching_time": ("s", "time in which the reaching floor takes a violation φ > 0 back"),
    "approach.enabled": ("—", "start in the approach phase (else in contact)"),
    "approach.speed": ("m/s", "tool speed along its z axis while approaching"),
    "approach.switch_force": ("N", "switch to contact once Fz ≤ this (< 0)"),
    "approach.gain": ("1/s", "rate of the approach's velocity loop"),
    "approach.lost_force": ("N", "contact counts as lost while Fz is above this (≤ 0, above switch_force)"),
    "approach.lost_ticks": ("ticks", "after this many ticks of lost contact, approach again (0: never)"),
    **{k: v for k, v in _SHARED.items() if k.startswith("safety.")},
}

#: The admittance controller's keys (§5, eqs. (39)–(44)).
ADMITTANCE = {
    "ts": _SHARED["ts"],
    "fz_ref": ("N", "normal force reference Fz,ref (< 0: pressing), eq. (43)"),
    "md": ("kg, kg·m²", "desired inertia Md (diagonal, tool axes x y z α β γ), eq. (39)"),
    "cd": ("N·s/m, N·m·s/rad", "desired damping Cd (diagonal), eq. (39)"),
    "kd": ("N/m, N·m/rad", "desired stiffness Kd (diagonal; 0 on z, α, β), eqs. (39)–(40)"),
    "ignore_lateral_forces": ("—", "§7.3: ignore Fx, Fy (pure position control in x, y)"),
    "posture.kv": _SHARED["posture.kv"],
    "posture.kp": _SHARED["posture.kp"],
    "posture.q0": _SHARED["posture.q0"],
    "tolerance": _SHARED["tolerance"],
    "relative_tolerance": _SHARED["relative_tolerance"],
    "jacobian_error": _SHARED["jacobian_error"],
    "jacobian_error_signs": _SHARED["jacobian_error_signs"],
    **{k: v for k, v in _SHARED.items() if k.startswith("safety.")},
    "lateral_limits": ("N", "Fx,max, Fy,max for the reported σ only (runs compare with the ASMC's)"),
}


def keys_of(config: Any) -> list[str]:
    """The dotted keys of a config's ``to_dict()``, in its order."""
    out: list[str] = []

    def walk(prefix: str, d: dict[str, Any]) -> None:
        for k, v in d.items():
            if isinstance(v, dict):
                walk(f"{prefix}{k}.", v)
            else:
                out.append(f"{prefix}{k}")

    walk("", config.to_dict())
    return out


def table(kind: str = "asmc") -> list[dict[str, Any]]:
    """Rows of ``key``, ``unit``, ``meaning`` and each preset's default
    (``AsmcConfig.PRESETS`` for ``"asmc"``, ``paper`` for ``"admittance"``)."""
    import asmc

    presets: dict[str, asmc.AsmcConfig | asmc.AdmittanceConfig]
    if kind == "asmc":
        described, presets = ASMC, {p: asmc.AsmcConfig.preset(p) for p in asmc.AsmcConfig.PRESETS}
    elif kind == "admittance":
        described, presets = ADMITTANCE, {"paper": asmc.AdmittanceConfig.paper()}
    else:
        raise ValueError(f"kind: 'asmc' or 'admittance', not {kind!r}")
    rows = []
    for key in keys_of(next(iter(presets.values()))):
        unit, meaning = described[key]
        rows.append({"key": key, "unit": unit, "meaning": meaning} | {p: c[key] for p, c in presets.items()})
    return rows


def docstring(kind: str = "asmc") -> str:
    """The keys as plain text for the config class's ``__doc__`` (what
    ``help()`` and IDEs show): one entry per key with its unit, meaning and
    each preset's default."""
    import textwrap

    out = ["Keys (``config[key]``; unit; what it is; defaults):", ""]
    for r in table(kind):
        presets = ", ".join(f"{p}() {_short(r[p])}" for p in r if p not in ("key", "unit", "meaning"))
        entry = f"- ``{r['key']}`` ({r['unit']}): {r['meaning']}. Default: {presets}."
        out += textwrap.wrap(entry, width=96, subsequent_indent="  ", break_long_words=False, break_on_hyphens=False)
    return "\n".join(out)


def _short(v: Any) -> str:
    if isinstance(v, list) and v and all(x == v[0] for x in v) and isinstance(v[0], dict):
        return f"{len(v)} × {v[0]}"
    return repr(v)


def markdown() -> str:
    """Both tables as Markdown (``docs/config-keys.md``)."""

    def cell(v: Any) -> str:
        if isinstance(v, list) and len(v) > 1 and all(x == v[0] for x in v) and isinstance(v[0], dict):
            v = f"{len(v)} × {v[0]}"  # the same for every row
        return str(v).replace("|", "\\|")

    parts = [
        "# Configuration keys\n",
        "Every key of `asmc.AsmcConfig` and `asmc.AdmittanceConfig` (`config[key] = value`, checked when set;"
        " `to_dict()` / `from_dict()`). Written by `scripts/docs` from `asmc.config_keys`; a test keeps it current.\n",
    ]
    for kind, title in (("asmc", "ASMC (`AsmcConfig`)"), ("admittance", "Admittance (`AdmittanceConfig`)")):
        rows = table(kind)
        presets = [k for k in rows[0] if k not in ("key", "unit", "meaning")]
        parts.append(f"\n## {title}\n")
        parts.append("| key | unit | " + " | ".join(f"`{p}()`" for p in presets) + " | what it is |")
        parts.append("|---|---|" + "---|" * len(presets) + "---|")
        for r in rows:
            values = " | ".join(f"`{cell(r[p])}`" for p in presets)
            parts.append(f"| `{r['key']}` | {r['unit']} | {values} | {cell(r['meaning'])} |")
    return "\n".join(parts) + "\n"
