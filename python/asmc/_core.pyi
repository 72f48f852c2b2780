"""Type stubs of the extension module ``asmc._core`` (hand-written, checked by
``python -m mypy.stubtest asmc``)."""

from typing import Any, ClassVar, Literal, final

import numpy as np
import numpy.typing as npt

_Array = npt.NDArray[np.float64]
__all__ = [
    "Admittance",
    "AdmittanceConfig",
    "Asmc",
    "AsmcConfig",
    "AsmcError",
    "Calibration",
    "Chain",
    "ChainError",
    "ControlFault",
    "Diagnostics",
    "DiagnosticsTable",
    "Driver",
    "Kinematics",
    "Recorder",
    "Tare",
    "VelocityCommand",
    "WrenchPipeline",
    "pseudo_inverse",
    "solve_hierarchy",
    "with_jacobian_error",
    "wrench_from_base",
]

class AsmcError(Exception):
    """Base class of asmc's errors."""

class ControlFault(AsmcError):
    """A controller tick produced no command; the caller must stop the arm."""

class ChainError(AsmcError):
    """A kinematic chain could not be built from the URDF."""

@final
class Calibration:
    """The calibration of a wrist sensor's tool from static poses out of
    contact: ``add(raw, base_from_sensor)`` once per pose (the sensor's raw
    reading (6,), N and N·m, sensor axes — best a mean over the pose's
    stillness — and the sensor's orientation ⁰Rₛ (3, 3)), then ``solve()``
    for the tool's mass, centre of mass and the sensor's bias by linear least
    squares (f = m u + b_f, τ = c × m u + b_τ, u gravity in sensor axes).
    ``gravity`` (3,) m/s², base frame (default [0, 0, −9.80665]). Raises
    ValueError on a bad argument and ControlFault on a NaN reading."""

    def __new__(cls, gravity: _Array | None = None) -> Calibration: ...
    def add(self, raw: _Array, base_from_sensor: _Array) -> None:
        """One static pose: the raw reading ``raw`` (6,) with the sensor at
        ``base_from_sensor`` (3, 3)."""

    @property
    def poses(self) -> int:
        """Poses added so far."""

    def solve(self) -> dict[str, Any]:
        """The estimate, a dict: ``mass`` (kg), ``com`` (3,) m in the sensor
        frame, ``bias`` (6,) N and N·m in sensor axes (for
        ``WrenchPipeline``), ``residual_force`` (N) and ``residual_torque``
        (N·m), the RMS misfits, ``excitation`` (0–1, how well the poses
        excite every parameter), ``weakest`` (the parameter least seen) and
        ``poses``. Warns (UserWarning) when the poses barely excite a
        parameter; ValueError with fewer than 2 poses or poses that cannot
        separate the parameters (e.g. turns about the vertical only)."""

@final
class Chain:
    """A serial chain of 6 or 7 joints (its `dof`) between two links of a URDF:
    the joint count is that of the moving joints on the path.

    Frames: every base-frame quantity is in the frame of `base_link`; the
    tool frame is that of `tip_link`, its z axis out of the tool (into the
    surface when pressing). Units: m, rad, s. Raises ``ChainError`` on a
    URDF it cannot use (a missing link, a branch, a floating joint, a joint
    count other than 6 or 7)."""

    @staticmethod
    def from_urdf(path: str, base: str, tip: str) -> Chain:
        """The chain from link ``base`` to link ``tip`` of the URDF file at
        ``path`` (joint origins, axes and limits as the URDF gives them)."""

    @staticmethod
    def from_urdf_string(urdf: str, base: str, tip: str) -> Chain:
        """The chain from link ``base`` to link ``tip`` of a URDF document
        given as a string."""

    @property
    def dof(self) -> int:
        """Number of moving joints, n (6 or 7): the length of every joint
        vector this chain takes or gives."""

    @property
    def joint_names(self) -> list[str]:
        """Names of the moving joints, base to tip (n strings)."""

    @property
    def base_link(self) -> str:
        """The base link: the frame of every base-frame quantity."""

    @property
    def tip_link(self) -> str:
        """The tip link: the tool frame, z out of the tool."""

    @property
    def lower_limits(self) -> _Array:
        """Lower position limits from the URDF, rad, shape (n,)."""

    @property
    def upper_limits(self) -> _Array:
        """Upper position limits from the URDF, rad, shape (n,)."""

    @property
    def velocity_limits(self) -> _Array:
        """Velocity limits from the URDF, rad/s, shape (n,)."""

    @property
    def effort_limits(self) -> _Array:
        """Effort limits from the URDF, N·m, shape (n,)."""

    def pose(self, q: _Array) -> tuple[_Array, _Array]:
        """Tool position (3,), m, in the base frame, and rotation base ← tool
        (3, 3) (its columns are the tool axes in the base frame) at joint
        positions ``q`` (n,), rad: the forward kinematics of eq. (1)."""

    def kinematics(self, q: _Array, qd: _Array | None = None) -> Kinematics:
        """Pose, Jacobians and J̇q̇ (eqs. 1–4) at joint positions ``q`` (n,),
        rad, and velocities ``qd`` (n,), rad/s (zeros if omitted)."""

@final
class Driver:
    """What every robot driver does each cycle, in one object: ``tick`` takes
    the joint state and the wrench with their ages (s, on the driver's own
    clock) and returns ``(command, diagnostics)``, the joint velocity
    command (n,) rad/s to send. Each tick: a state or wrench older than
    ``max_state_age`` / ``max_wrench_age`` (default two control periods),
    or with a negative or NaN age, stops the arm; a tare under way
    (``tare_ticks`` at the start, or ``tare``) holds the arm at rest while
    it reads the bias; the wrench goes through ``pipeline`` (a copy of it:
    bias, the tool's weight at this tick's orientation, sensor → tool frame,
    low-pass; None: the reading is already the tool wrench); the
    controller (a copy of ``controller``) steps; its q̈c is integrated into
    the command within the limits of ``command`` (an
    ``asmc.VelocityCommand``, copied with its current command). On any stop
    (a ControlFault's cause, a stale stream, ``stop()``) the command ramps
    to rest within the same limits and stays there until ``restart()``:
    ``tick`` itself never raises on what it reads, ``status`` and
    ``stop_reason`` say why. Raises ValueError naming a bad argument."""

    def __new__(
        cls,
        controller: Asmc | Admittance,
        command: VelocityCommand,
        pipeline: WrenchPipeline | None = None,
        max_state_age: float | None = None,
        max_wrench_age: float | None = None,
        tare_ticks: int = 0,
    ) -> Driver: ...
    def tick(
        self,
        q: _Array,
        qd: _Array,
        wrench: _Array,
        reference: _Array,
        state_age: float = 0.0,
        wrench_age: float = 0.0,
        wrench_at: _Array | None = None,
        reference_velocity: _Array | None = None,
        reference_acceleration: _Array | None = None,
    ) -> tuple[_Array, Diagnostics | None]:
        """One cycle: ``(command, diagnostics)``, ``command`` (n,) rad/s the
        joint velocities to send, ``diagnostics`` the controller's tick
        (``Diagnostics``; its ``wrench`` is the one the controller read) or
        None when it did not run (taring, stopping, stopped: see
        ``status``).

        ``q`` (n,) rad, ``qd`` (n,) rad/s, ``state_age`` s: the joint state
        and how old it is. ``wrench`` (6,) N and N·m, ``wrench_age`` s: the
        sensor's raw reading (sensor axes, about its origin, the tool's
        weight and bias in it), or with ``wrench_at`` (3,) m given, the
        environment's wrench on the robot in the base frame about that point
        (a Franka's or UR's estimate: moved to the tool frame and low-passed
        only). ``reference`` (6,) and the optional ``reference_velocity``,
        ``reference_acceleration``: as ``Asmc.step``."""

    @property
    def status(self) -> Literal["taring", "running", "stopping", "stopped"]:
        """``"taring"``, ``"running"``, ``"stopping"`` (ramping to rest) or
        ``"stopped"`` (at rest, until ``restart``): what the next ``tick``
        does (after a tare's last reading, ``"running"``)."""

    @property
    def stop_reason(self) -> str | None:
        """Why the arm is stopped (the fault's message), or None."""

    def stop(self) -> None:
        """Stop the arm: from the next tick the command ramps to rest."""

    def restart(self) -> None:
        """After a stop, once at rest: clear it and start the controller over.
        ValueError while the command is still ramping down."""

    def tare(self, ticks: int) -> None:
        """Tare over the next ``ticks`` readings, the arm held at rest, then
        start the controller over. ValueError in contact (re-taring there
        would step the command; lift off first)."""

    def hold(self, qd: _Array) -> None:
        """Start from the velocity command the arm holds now, ``qd`` (n,)
        rad/s."""

    @property
    def command(self) -> _Array:
        """The current joint velocity command, shape (n,), rad/s."""

    @property
    def bias(self) -> _Array:
        """The pipeline's bias, shape (6,), N and N·m, sensor axes (after a
        tare, the tare's)."""

    def compensate(self, raw: _Array, q: _Array) -> _Array:
        """The wrench the controller would read from ``raw`` (6,) with the
        tool at ``q`` (n,), shape (6,), N and N·m, without the filter: the
        pipeline's ``compensate``."""

    @property
    def phase(self) -> Literal["approach", "contact"]:
        """The controller's phase: ``"approach"`` or ``"contact"``."""

    @property
    def ts(self) -> float:
        """The control period ts, s: call ``tick`` this often."""

    @property
    def dof(self) -> int:
        """Joint count n."""

@final
class Kinematics:
    """Kinematics of a chain at one state (``Chain.kinematics``), n its joint
    count. Twists and Jacobian rows are ``[v; ω]``: linear velocity of the
    tool frame's origin (m/s), then angular velocity (rad/s)."""

    @property
    def position(self) -> _Array:
        """Tool position, m, in the base frame, shape (3,)."""

    @property
    def rotation(self) -> _Array:
        """Rotation base ← tool, shape (3, 3): its columns are the tool axes in
        the base frame."""

    @property
    def rpy(self) -> _Array:
        """Tool orientation ``[α β γ]``, rad, shape (3,), with
        R = Rx(α) Ry(β) Rz(γ) (the paper's angles, eq. 4; not URDF's
        ``rpy`` order)."""

    @property
    def pose_vector(self) -> _Array:
        """The paper's pose ``p = [x y z α β γ]``, m and rad, shape (6,): the
        form of a controller's ``reference``."""

    @property
    def jacobian_base(self) -> _Array:
        """Geometric Jacobian J₀ in base axes, shape (6, n), rows ``[v; ω]``:
        m/s and rad/s per rad/s of joint rate."""

    @property
    def jacobian_tool(self) -> _Array:
        """Geometric Jacobian Jn in tool axes, shape (6, n), rows ``[v; ω]``:
        m/s and rad/s per rad/s of joint rate (eq. 4)."""

    @property
    def jdot_qdot_base(self) -> _Array:
        """J̇₀ q̇ in base axes, m/s² and rad/s², shape (6,): the twist
        acceleration at q̈ = 0."""

    @property
    def jdot_qdot_tool(self) -> _Array:
        """J̇n q̇ in tool axes, m/s² and rad/s², shape (6,) (the J̇ q̇ of eq. 3
        in tool axes)."""

    def analytic_jacobian(self) -> _Array:
        """Analytic Jacobian J = L R Jn (eq. 4), shape (6, n): maps q̇ (rad/s)
        to ṗ (m/s, rad/s).
        Raises ValueError where cos β ≈ 0 (the angles' singularity)."""

@final
class Diagnostics:
    """What a controller tick computed besides ``qdd``, for plots and logs
    (arrays are built on access). Level-1 rows are always in the order
    (z, α, β, x, y): the normal force, the two tilt torques, the two lateral
    forces. n is the chain's joint count."""

    @property
    def qdd(self) -> _Array:
        """The commanded joint accelerations q̈c of this tick, shape (n,),
        rad/s² (the ``qdd`` that ``step`` returned)."""

    @property
    def q(self) -> _Array:
        """The joint positions the tick read, shape (n,), rad."""

    @property
    def qd(self) -> _Array:
        """The joint velocities the tick read, shape (n,), rad/s."""

    @property
    def wrench(self) -> _Array:
        """The wrench the tick read, shape (6,), N and N·m (environment on the
        tool, tool axes)."""

    @property
    def reference(self) -> _Array:
        """The reference pose of the tick, shape (6,), m and rad, base frame."""

    @property
    def phase(self) -> str:
        """``"approach"`` (moving along the tool z axis to the surface) or
        ``"contact"`` (the sliding-mode level 1 on)."""

    @property
    def sigma(self) -> _Array:
        """σ of the level-1 rows (z, α, β, x, y), shape (5,), N and N·m:
        Fz − Fz,ref, Fα, Fβ, |Fx| − Fx,max, |Fy| − Fy,max (eqs. 27–32;
        the last two ≤ 0 while the lateral bound holds)."""

    @property
    def phi(self) -> _Array:
        """φ = σ + K σ̇ of the level-1 rows (eqs. 18–19), shape (5,), N and
        N·m; the sliding surfaces (equalities φ = 0, inequalities φ ≤ 0)."""

    @property
    def active(self) -> list[bool]:
        """Which level-1 rows were in use this tick (5 booleans, z α β x y): an
        inequality row only while violated (φ > 0)."""

    @property
    def weights(self) -> _Array:
        """Weights W̄ of the level-1 rows after this tick's adaptation (eqs.
        21–22), shape (5,), dimensionless."""

    @property
    def gains(self) -> _Array:
        """Effective switching gains W̄ u⁺ of this tick (Fig. 3's u⁺ₓ; with the
        reaching floor, the floored weights), shape (5,), in the units of
        ``u_plus`` (``asmc.config_keys``)."""

    @property
    def band_per_stiffness(self) -> _Array:
        """Chattering band per unit contact stiffness, Ts u⁺ W̄ (eq. 20), shape
        (5,), m and rad: times the stiffness (N/m, N·m/rad) it is the band in
        N and N·m."""

    @property
    def rank_level1(self) -> int:
        """Rank of the active level-1 rows (≤ 5)."""

    @property
    def residual_level1(self) -> _Array:
        """Level-1 residual A₁ q̈c − b₁ (eq. 7), shape (5,), in the units of
        b₁ (those of ``gains``)."""

    @property
    def residual_level2(self) -> _Array:
        """Level-2 residual A₂ q̈c − b₂ (eq. 37), shape (6,), m/s² and rad/s²."""

    @property
    def residual_level3(self) -> _Array:
        """Level-3 residual q̈c − b₃ (eq. 38), shape (n,), rad/s²."""

    @property
    def contributions(self) -> _Array:
        """Each level's term of q̈c (eq. 7), shape (3, n), rad/s²: the rows sum
        to ``qdd``."""

    @property
    def pose(self) -> _Array:
        """Measured pose p = [x y z α β γ], m and rad, shape (6,), base frame."""

    @property
    def active_work(self) -> _Array:
        """The safety monitor's one-sided sums of the contact's work on the
        tool after this tick, J, shape (4,): along tool x, y and about tool
        x, y (``safety.max_active_work``, ``safety.max_active_work_torque``
        stop the arm past their limits)."""

    @property
    def pose_error(self) -> _Array:
        """Pose error fed to level 2, pref − p with the angles wrapped and the
        error bounded (``tracking.max_position_error``,
        ``tracking.max_angle_error``), m and rad, shape (6,)."""

@final
class DiagnosticsTable:
    """A run's :class:`Diagnostics` kept tick by tick, for its traces.
    ``push(d)`` copies a tick's wrench, pose, weights, gains, σ, φ,
    active rows, contact phase and active work into buffers made once for
    ``capacity`` ticks (no allocation a tick); ``columns()`` gives them
    back as arrays of ``len(table)`` rows. The same values as the
    ``Diagnostics`` getters, bit for bit.

    >>> import asmc, numpy as np
    >>> from asmc.sim import arms
    >>> chain = arms.load("sawyer").chain()
    >>> cfg = asmc.AsmcConfig.sawyer()
    >>> cfg["approach.enabled"] = False
    >>> ctl = asmc.Asmc(chain, cfg)
    >>> q = np.array(cfg["posture.q0"])
    >>> p = chain.kinematics(q).pose_vector
    >>> table = asmc.DiagnosticsTable(100)
    >>> for k in range(3):
    ...     qdd, d = ctl.step(q, np.zeros(7), np.array([0.0, 0.0, -14.0 - k, 0.0, 0.0, 0.0]), p)
    ...     table.push(d)
    >>> cols = table.columns()
    >>> len(table), cols["wrench"].shape, cols["active"].shape, bool(cols["contact"].all())
    (3, (3, 6), (3, 5), True)"""

    def __new__(cls, capacity: int) -> DiagnosticsTable: ...
    def push(self, d: Diagnostics) -> None:
        """Append one tick's diagnostics (IndexError once ``capacity`` ticks
        are in)."""

    def __len__(self) -> int: ...
    def columns(self) -> dict[str, _Array]:
        """The ticks pushed so far as arrays (copies), ``len(table)`` rows
        each: ``wrench`` (6), ``pose`` (6), ``weights``, ``gains``,
        ``sigma``, ``phi`` (5: z α β x y), ``active_work`` (4), ``active``
        (5 booleans) and ``contact`` (one boolean a tick: the phase was
        ``"contact"``)."""

@final
class AsmcConfig:
    """Configuration of ``Asmc``: every field of the Rust ``asmc_core::asmc::Config``
    by its dotted key (``config["tracking.kv"] = 4.0``), SI units (m, rad,
    s, N, N·m), checked when set (a ``ValueError`` names the field).
    ``AsmcConfig.sawyer()`` is the default, ``AsmcConfig.paper()`` §6.1 as
    printed; ``to_dict()`` lists every key with its value, and the list
    below (``asmc.config_keys``, also docs/config-keys.md) gives each key's
    unit, meaning, equation and defaults. The presets hold
    the Sawyer's 7-joint home posture: for another arm set
    ``config["posture.q0"]`` to its home, one angle per joint (rad), which
    also sets the joint count ``dof`` the config is for.

    Keys (``config[key]``; unit; what it is; defaults):

    - ``ts`` (s): control period Ts. Default: sawyer() 0.02, paper() 0.02, authors() 0.02.
    - ``targets.fz_ref`` (N): normal force reference Fz,ref (< 0: pressing; the wrench is the
      environment's on the tool), eq. (18). Default: sawyer() -15.0, paper() -15.0, authors() -15.0.
    - ``targets.fx_max`` (N): lateral force bound Fx,max of the inequality |Fx| ≤ Fx,max, eq. (19).
      Default: sawyer() 20.0, paper() 20.0, authors() 20.0.
    - ``targets.fy_max`` (N): lateral force bound Fy,max, eq. (19). Default: sawyer() 20.0, paper()
      20.0, authors() 20.0.
    - ``targets.k`` (s): rate constants K of φ = σ + K σ̇ per level-1 row (z, α, β, x, y), at most
      100 s, eqs. (27)–(33). Default: sawyer() [0.15, 0.15, 0.15, 0.15, 0.15], paper() [0.15, 0.15,
      0.15, 0.15, 0.15], authors() [0.15, 0.15, 0.15, 0.15, 0.15].
    - ``u_plus`` (m/s², rad/s²): switching gain u⁺ of level 1, eq. (34). Default: sawyer() 0.06,
      paper() 0.06, authors() 0.06.
    - ``weights`` (—): initial weights W̄ per level-1 row (z, α, β, x, y); the effective gain is W̄
      u⁺. Default: sawyer() [0.33, 0.3, 0.3, 0.069, 0.069], paper() [0.33, 16.0, 16.0, 0.069,
      0.069], authors() [0.33, 16.0, 16.0, 0.069, 0.069].
    - ``level1_scale`` (—): per-row factors c on level 1's rows of A₁ (z, α, β, x, y), b₁ unscaled:
      a row moves at W̄ u⁺ / c (1: eq. (34); authors: the authors' code's units, 2, 15, 15, 4, 4).
      Default: sawyer() [1.0, 1.0, 1.0, 1.0, 1.0], paper() [1.0, 1.0, 1.0, 1.0, 1.0], authors()
      [2.0, 15.0, 15.0, 4.0, 4.0].
    - ``gain_modes`` (—): per row {mode: adaptive, mu (1/s), window (ticks), leak (1/s, toward the
      initial weight; 0: the paper)} — ASG, eqs. (21)–(22) — or {mode: fixed} — FSG. Default:
      sawyer() [{'mode': 'adaptive', 'mu': 0.02, 'window': 1, 'leak': 0.04}, {'mode': 'adaptive',
      'mu': 0.02, 'window': 1, 'leak': 0.04}, {'mode': 'adaptive', 'mu': 0.02, 'window': 1, 'leak':
      0.04}, {'mode': 'adaptive', 'mu': 0.02, 'window': 1, 'leak': 0.0}, {'mode': 'adaptive', 'mu':
      0.02, 'window': 1, 'leak': 0.0}], paper() 5 × {'mode': 'adaptive', 'mu': 0.02, 'window': 1,
      'leak': 0.0}, authors() 5 × {'mode': 'adaptive', 'mu': 0.02, 'window': 1, 'leak': 0.0}.
    - ``max_weights`` (—): upper bounds on the adaptive weights per row (None: unbounded, the
      paper's laws); sawyer: W̄z ≤ 1.0. Default: sawyer() [1.0, None, None, None, None], paper()
      [None, None, None, None, None], authors() [None, None, None, None, None].
    - ``tracking.kv`` (1/s): level 2 velocity gain KT,v, eq. (37). Default: sawyer() 5.0, paper()
      5.0, authors() 5.0.
    - ``tracking.kp`` (1/s²): level 2 position gain KT,p, eq. (37). Default: sawyer() 3.0, paper()
      3.0, authors() 3.0.
    - ``tracking.u_plus`` (m/s², rad/s²): level 2 switching gain u⁺T, eq. (37). Default: sawyer()
      0.01, paper() 0.01, authors() 0.01.
    - ``tracking.normal_rows`` (—): level 2's z, α, β rows: zero_error (the paper's A₂ = J with zero
      error there) or masked. Default: sawyer() 'zero_error', paper() 'zero_error', authors()
      'zero_error'.
    - ``tracking.max_position_error`` (m): the position error fed to (37) is scaled down to this
      length. Default: sawyer() 0.05, paper() 0.05, authors() 0.05.
    - ``tracking.max_angle_error`` (rad): each angle error fed to (37) is clamped to ± this.
      Default: sawyer() 0.5, paper() 0.5, authors() 0.5.
    - ``posture.kv`` (1/s): level 3 velocity gain K3,v, eq. (38). Default: sawyer() 0.5, paper()
      0.5, authors() 0.5.
    - ``posture.kp`` (1/s²): level 3 position gain K3,p, eq. (38). Default: sawyer() 1.0, paper()
      1.0, authors() 1.0.
    - ``posture.q0`` (rad): home posture q0 (one per joint), eq. (38). Default: sawyer() [0.003,
      -0.577, 0.002, 2.044, -0.067, 0.104, 3.382], paper() [0.003, -0.577, 0.002, 2.044, -0.067,
      0.104, 3.382], authors() [0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382].
    - ``tolerance`` (—): absolute tolerance on singular values in the hierarchy (7)–(8). Default:
      sawyer() 1e-09, paper() 1e-09, authors() 1e-09.
    - ``relative_tolerance`` (—): also drop singular values ≤ this × σ_max of each level's block, as
      NumPy's pinv(rcond) (None: off; the authors' scripts: 0.01). Default: sawyer() None, paper()
      None, authors() None.
    - ``rate_filter_hz`` (Hz): cut-off of a first-order low-pass on Ḟ (None: the paper's plain
      backward difference). Default: sawyer() None, paper() None, authors() None.
    - ``jacobian_error`` (—): relative Jacobian error je of eq. (45), for §7.4 (0: none; |je| < 1).
      Default: sawyer() 0.0, paper() 0.0, authors() 0.0.
    - ``jacobian_error_signs`` (—): which S of eq. (45), its rows 4–6 being illegible in the print:
      0 asmc's, 1 and 2 the print read two ways, ≥ 3 drawn at random (seed). Default: sawyer() 0,
      paper() 0, authors() 0.
    - ``reaching_floor`` (—): margin of the reaching floor on active lateral rows (not in the paper;
      None: the paper's law (22) alone), from condition (15). Default: sawyer() 1.5, paper() None,
      authors() None.
    - ``reaching_stiffness`` (N/m): lateral contact stiffness the reaching floor assumes. Default:
      sawyer() 2000.0, paper() 2000.0, authors() 2000.0.
    - ``reaching_time`` (s): time in which the reaching floor takes a violation φ > 0 back. Default:
      sawyer() 0.1, paper() 0.1, authors() 0.1.
    - ``approach.enabled`` (—): start in the approach phase (else in contact). Default: sawyer()
      True, paper() True, authors() True.
    - ``approach.speed`` (m/s): tool speed along its z axis while approaching. Default: sawyer()
      0.005, paper() 0.005, authors() 0.005.
    - ``approach.switch_force`` (N): switch to contact once Fz ≤ this (< 0). Default: sawyer()
      -15.0, paper() -15.0, authors() -15.0.
    - ``approach.gain`` (1/s): rate of the approach's velocity loop. Default: sawyer() 10.0, paper()
      10.0, authors() 10.0.
    - ``approach.lost_force`` (N): contact counts as lost while Fz is above this (≤ 0, above
      switch_force). Default: sawyer() -1.0, paper() -1.0, authors() -1.0.
    - ``approach.lost_ticks`` (ticks): after this many ticks of lost contact, approach again (0:
      never). Default: sawyer() 10, paper() 10, authors() 10.
    - ``safety.max_normal_force`` (N): stop beyond this |Fz| (Fault ForceLimit). Default: sawyer()
      100.0, paper() 100.0, authors() 100.0.
    - ``safety.max_lateral_force`` (N): stop beyond this |Fx|, |Fy| (Fault ForceLimit). Default:
      sawyer() 50.0, paper() 50.0, authors() 50.0.
    - ``safety.max_torque`` (N·m): stop beyond this |Fα|, |Fβ|, |Fγ| (Fault ForceLimit). Default:
      sawyer() 3.0, paper() 3.0, authors() 3.0.
    - ``safety.max_pull`` (N): stop when Fz pulls beyond this (> 0): a surface only pushes (Fault
      Pull). Default: sawyer() 5.0, paper() 5.0, authors() 5.0.
    - ``safety.min_singular_value`` (units of A₁): stop when the active level-1 rows' smallest
      singular value falls below (Fault Singular, §4.6.2). Default: sawyer() 1e-06, paper() 1e-06,
      authors() 1e-06.
    - ``safety.frozen_ticks`` (ticks): stop after this many bit-identical wrenches in a row (Fault
      Frozen; 0: off). Default: sawyer() 10, paper() 10, authors() 10.
    - ``safety.max_active_work`` (J): stop when the contact does more work than this on the tool
      along tool x, y (a flipped Fx, Fy; Fault ActiveWork; None: off). Default: sawyer() 1.0,
      paper() 1.0, authors() 1.0.
    - ``safety.max_active_work_torque`` (J): the same about tool x, y (a flipped Fα, Fβ; None: off).
      Default: sawyer() 0.1, paper() 0.1, authors() 0.1.
    - ``safety.work_time`` (s): forgetting time of the contact-work sums. Default: sawyer() 30.0,
      paper() 30.0, authors() 30.0.
    - ``safety.joint_limit_margin`` (rad or m): stop this far inside a joint's URDF limits (Fault
      JointLimit; None: off). Default: sawyer() 0.01, paper() 0.01, authors() 0.01."""

    @staticmethod
    def paper() -> AsmcConfig:
        """§6.1 as printed (orientation weights 16: unstable in simulation;
        the paper's inequality law, no reaching floor)."""

    @staticmethod
    def sawyer() -> AsmcConfig:
        """§6.1 with orientation weights 0.3, the reaching floor at margin 1.5
        (``reaching_floor``), which keeps |Fx|, |Fy| within their limits
        over obstacles, the equality rows' weights leaking back toward their
        initial values (``gain_modes[i].leak`` = 0.04/s: law (21) settles on
        a loop with latency and noise) and W̄z bounded at 1.0
        (``max_weights``, a safety net); the default. Set
        ``reaching_floor = None``, ``gain_modes[0..3].leak = 0`` and
        ``max_weights = [None] * 5`` for the paper's laws (21)–(22) alone."""

    @staticmethod
    def authors() -> AsmcConfig:
        """§6.1 as printed in the units of the authors' robot code: the
        printed weights with level 1's rows of A₁ multiplied by
        ``level1_scale`` = [2, 15, 15, 4, 4] (z, α, β, x, y), so W̄α = 16
        acts as 16/15 does in eq. (34)'s units; otherwise ``paper()``."""

    @staticmethod
    def preset(name: str) -> AsmcConfig:
        """A preset by name, one of ``AsmcConfig.PRESETS`` (ValueError for
        another)."""
    PRESETS: ClassVar[list[str]]

    @staticmethod
    def from_dict(d: dict[str, Any]) -> AsmcConfig:
        """The defaults with the entries of a (nested) dict applied;
        unknown keys and bad values raise ValueError naming them."""

    def to_dict(self) -> dict[str, Any]:
        """Every field as a nested dict of plain Python values."""

    def __getitem__(self, key: str, /) -> Any: ...
    def __setitem__(self, key: str, value: Any, /) -> None: ...
    @property
    def dof(self) -> int:
        """Joint count n the config is for: the length of ``posture.q0``."""

@final
class AdmittanceConfig:
    """Configuration of ``Admittance`` (the Rust
    ``asmc_core::admittance::AdmittanceConfig``) by dotted key, SI units,
    torques in N·m, checked when set. ``AdmittanceConfig.paper()`` is §7.1;
    ``to_dict()`` lists every key with its value and the list below
    (``asmc.config_keys``) describes each. As for
    ``AsmcConfig``, ``config["posture.q0"]`` (rad, one per joint) sets the
    joint count ``dof``; the preset is the Sawyer's (7).

    Keys (``config[key]``; unit; what it is; defaults):

    - ``ts`` (s): control period Ts. Default: paper() 0.02.
    - ``fz_ref`` (N): normal force reference Fz,ref (< 0: pressing), eq. (43). Default: paper()
      -15.0.
    - ``md`` (kg, kg·m²): desired inertia Md (diagonal, tool axes x y z α β γ), eq. (39). Default:
      paper() [37.0, 37.0, 48.0, 1.0, 1.0, 1.0].
    - ``cd`` (N·s/m, N·m·s/rad): desired damping Cd (diagonal), eq. (39). Default: paper() [187.0,
      187.0, 240.0, 5.0, 5.0, 5.0].
    - ``kd`` (N/m, N·m/rad): desired stiffness Kd (diagonal; 0 on z, α, β), eqs. (39)–(40). Default:
      paper() [250.0, 250.0, 0.0, 0.0, 0.0, 0.5].
    - ``ignore_lateral_forces`` (—): §7.3: ignore Fx, Fy (pure position control in x, y). Default:
      paper() False.
    - ``posture.kv`` (1/s): level 3 velocity gain K3,v, eq. (38). Default: paper() 0.5.
    - ``posture.kp`` (1/s²): level 3 position gain K3,p, eq. (38). Default: paper() 1.0.
    - ``posture.q0`` (rad): home posture q0 (one per joint), eq. (38). Default: paper() [0.003,
      -0.577, 0.002, 2.044, -0.067, 0.104, 3.382].
    - ``tolerance`` (—): absolute tolerance on singular values in the hierarchy (7)–(8). Default:
      paper() 1e-09.
    - ``relative_tolerance`` (—): also drop singular values ≤ this × σ_max of each level's block, as
      NumPy's pinv(rcond) (None: off; the authors' scripts: 0.01). Default: paper() None.
    - ``jacobian_error`` (—): relative Jacobian error je of eq. (45), for §7.4 (0: none; |je| < 1).
      Default: paper() 0.0.
    - ``jacobian_error_signs`` (—): which S of eq. (45), its rows 4–6 being illegible in the print:
      0 asmc's, 1 and 2 the print read two ways, ≥ 3 drawn at random (seed). Default: paper() 0.
    - ``safety.max_normal_force`` (N): stop beyond this |Fz| (Fault ForceLimit). Default: paper()
      100.0.
    - ``safety.max_lateral_force`` (N): stop beyond this |Fx|, |Fy| (Fault ForceLimit). Default:
      paper() 50.0.
    - ``safety.max_torque`` (N·m): stop beyond this |Fα|, |Fβ|, |Fγ| (Fault ForceLimit). Default:
      paper() 3.0.
    - ``safety.max_pull`` (N): stop when Fz pulls beyond this (> 0): a surface only pushes (Fault
      Pull). Default: paper() 5.0.
    - ``safety.min_singular_value`` (units of A₁): stop when the active level-1 rows' smallest
      singular value falls below (Fault Singular, §4.6.2). Default: paper() 1e-06.
    - ``safety.frozen_ticks`` (ticks): stop after this many bit-identical wrenches in a row (Fault
      Frozen; 0: off). Default: paper() 10.
    - ``safety.max_active_work`` (J): stop when the contact does more work than this on the tool
      along tool x, y (a flipped Fx, Fy; Fault ActiveWork; None: off). Default: paper() 1.0.
    - ``safety.max_active_work_torque`` (J): the same about tool x, y (a flipped Fα, Fβ; None: off).
      Default: paper() 0.1.
    - ``safety.work_time`` (s): forgetting time of the contact-work sums. Default: paper() 30.0.
    - ``safety.joint_limit_margin`` (rad or m): stop this far inside a joint's URDF limits (Fault
      JointLimit; None: off). Default: paper() 0.01.
    - ``lateral_limits`` (N): Fx,max, Fy,max for the reported σ only (runs compare with the ASMC's).
      Default: paper() [20.0, 20.0]."""

    @staticmethod
    def paper() -> AdmittanceConfig:
        """§7.1."""

    @staticmethod
    def from_dict(d: dict[str, Any]) -> AdmittanceConfig:
        """The defaults with the entries of a (nested) dict applied;
        unknown keys and bad values raise ValueError naming them."""

    def to_dict(self) -> dict[str, Any]:
        """Every field as a nested dict of plain Python values."""

    def __getitem__(self, key: str, /) -> Any: ...
    def __setitem__(self, key: str, value: Any, /) -> None: ...
    @property
    def dof(self) -> int:
        """Joint count n the config is for: the length of ``posture.q0``."""

@final
class Asmc:
    """The ASMC controller (paper §3–4) for a chain of 6 or 7 joints:
    level 1 holds Fz = Fz,ref and Fα = Fβ = 0 and bounds |Fx|, |Fy| with
    adaptive sliding-mode rows, level 2 tracks the reference, level 3
    keeps the home posture ``posture.q0``; ``Asmc(chain, config)``."""

    def __new__(cls, chain: Chain, config: AsmcConfig) -> Asmc: ...
    def step(
        self,
        q: _Array,
        qd: _Array,
        wrench: _Array,
        reference: _Array,
        reference_velocity: _Array | None = None,
        reference_acceleration: _Array | None = None,
    ) -> tuple[_Array, Diagnostics]:
        """One tick (``config["ts"]`` apart): returns ``(qdd, diagnostics)``,
        ``qdd`` the commanded joint accelerations q̈c (n,), rad/s²,
        to be integrated once into the velocity command.

        ``q`` (n,) rad and ``qd`` (n,) rad/s: the measured joint
        state. ``wrench`` (6,): ``[Fx Fy Fz Fα Fβ Fγ]`` that the
        environment exerts on the tool, in tool axes at the tool
        frame's origin, N and N·m (pressing gives Fz < 0).
        ``reference`` (6,): the pose ``[x y z α β γ]`` to track, m and
        rad, base frame; with ``reference_velocity`` and
        ``reference_acceleration`` (6,) both given, a trajectory
        with feed-forward (eq. 37). Arrays are float64.

        Raises ControlFault when the tick gives no command (stop
        the arm: see docs/safety.md), a NaN or infinite input among
        them (the message names it), and ValueError on an argument
        of the wrong shape or dtype, naming it. ``diagnostics``
        also holds what the tick read, for ``Recorder.record``."""

    def reset(self) -> None:
        """Start over: histories (rates, the fault checks); the ASMC
        also resets its weights and goes back to the approach phase."""

    @property
    def dof(self) -> int:
        """Joint count n of the chain it controls."""

    @property
    def phase(self) -> str:
        """The phase the next tick starts in: ``"approach"`` or
        ``"contact"`` (see ``Diagnostics.phase``; the admittance
        controller is always in contact)."""

    @property
    def ts(self) -> float:
        """The control period ts, s: call ``step`` this often."""

    @property
    def force_targets(self) -> dict[str, float]:
        """The forces it holds the contact to, N: ``{"fz_ref": …,
        "fx_max": …, "fy_max": …}`` (Fz → fz_ref < 0, |Fx| ≤ fx_max,
        |Fy| ≤ fy_max)."""

    @property
    def config(self) -> AsmcConfig:
        """A copy of the configuration."""

@final
class Admittance:
    """The admittance baseline (paper §5, eqs. 39–44) for a chain of 6 or 7
    joints; ``Admittance(chain, config)``."""

    def __new__(cls, chain: Chain, config: AdmittanceConfig) -> Admittance: ...
    def step(
        self,
        q: _Array,
        qd: _Array,
        wrench: _Array,
        reference: _Array,
        reference_velocity: _Array | None = None,
        reference_acceleration: _Array | None = None,
    ) -> tuple[_Array, Diagnostics]:
        """One tick (``config["ts"]`` apart): returns ``(qdd, diagnostics)``,
        ``qdd`` the commanded joint accelerations q̈c (n,), rad/s²,
        to be integrated once into the velocity command.

        ``q`` (n,) rad and ``qd`` (n,) rad/s: the measured joint
        state. ``wrench`` (6,): ``[Fx Fy Fz Fα Fβ Fγ]`` that the
        environment exerts on the tool, in tool axes at the tool
        frame's origin, N and N·m (pressing gives Fz < 0).
        ``reference`` (6,): the pose ``[x y z α β γ]`` to track, m and
        rad, base frame; with ``reference_velocity`` and
        ``reference_acceleration`` (6,) both given, a trajectory
        with feed-forward (eq. 37). Arrays are float64.

        Raises ControlFault when the tick gives no command (stop
        the arm: see docs/safety.md), a NaN or infinite input among
        them (the message names it), and ValueError on an argument
        of the wrong shape or dtype, naming it. ``diagnostics``
        also holds what the tick read, for ``Recorder.record``."""

    def reset(self) -> None:
        """Start over: histories (rates, the fault checks); the ASMC
        also resets its weights and goes back to the approach phase."""

    @property
    def dof(self) -> int:
        """Joint count n of the chain it controls."""

    @property
    def phase(self) -> str:
        """The phase the next tick starts in: ``"approach"`` or
        ``"contact"`` (see ``Diagnostics.phase``; the admittance
        controller is always in contact)."""

    @property
    def ts(self) -> float:
        """The control period ts, s: call ``step`` this often."""

    @property
    def force_targets(self) -> dict[str, float]:
        """The forces it holds the contact to, N: ``{"fz_ref": …,
        "fx_max": …, "fy_max": …}`` (Fz → fz_ref < 0, |Fx| ≤ fx_max,
        |Fy| ≤ fy_max)."""

    @property
    def config(self) -> AdmittanceConfig:
        """A copy of the configuration."""

@final
class Recorder:
    """Records a run to an MCAP file that Foxglove opens (topics in the Rust
    docs of `asmc-mcap`); chunks are closed every second of log time, so a
    killed run still leaves a readable file. Encoding, compression and I/O
    run on a writer thread (`asmc_mcap::BackgroundRecorder`): a call only
    copies its data into a queue. Use as a context manager."""

    def __new__(
        cls, path: str, metadata: dict[str, str] | None = None, chain: Chain | None = None, dof: int | None = None
    ) -> Recorder: ...
    @property
    def dof(self) -> int:
        """Joint count n of the ticks it records."""

    def record(self, time: float, diagnostics: Diagnostics, qd_command: _Array) -> None:
        """Record one tick at ``time`` (s of robot or simulation time, ≥ 0):
        what ``diagnostics`` (the second result of that tick's ``step``)
        holds — the joint state, wrench and reference the controller read,
        its q̈c and what it computed — and the joint velocity command sent,
        ``qd_command`` (n,) rad/s (e.g. ``VelocityCommand.update``'s). The
        tick crosses into Rust once, in ``step``."""

    def scene(
        self, time: float, boxes: list[tuple[str, _Array, _Array, _Array, tuple[float, float, float, float]]]
    ) -> None:
        """``/scene`` at ``time`` (s): boxes as ``(id, position (3,) m,
        rotation (3, 3), size (3,) m (full edge lengths), rgba (4 floats in
        0–1))`` in the base frame."""

    def targets(self, time: float, fz_ref: float, fx_max: float, fy_max: float) -> None:
        """``/asmc/targets`` at ``time`` (s): ``Fz,ref`` and the lateral limits
        (N) the run holds the wrench to (also ``fx_min = −fx_max``,
        ``fy_min = −fy_max``), for plots beside ``/wrench``."""

    def raw_wrench(self, time: float, wrench: _Array) -> None:
        """``/ft_sensor/raw`` at ``time`` (s): a raw wrench reading (6,), N and
        N·m, in the sensor's convention."""

    def raw_wrenches(self, time: float, dt: float, wrenches: _Array) -> None:
        """``/ft_sensor/raw`` for several readings at once: row ``i`` of
        ``wrenches`` (k, 6) at ``time + i dt`` (s), e.g. every physics step
        of one tick."""

    def log(self, time: float, level: str, message: str) -> None:
        """A ``/log`` message at ``time`` (s); ``level`` is "debug", "info",
        "warning" or "error"."""

    def set_flush_interval(self, seconds: float) -> None:
        """Close a chunk at least every ``seconds`` of log time (default 1 s):
        what a killed run can lose."""

    def close(self) -> None:
        """Write the summary and close the file (again: no-op)."""

    def __enter__(self) -> Recorder: ...
    def __exit__(self, *_args: object) -> bool: ...

@final
class VelocityCommand:
    """The joint velocity command of a velocity-controlled arm (paper §4.6.1):
    each tick ``update(qdd)`` integrates the controller's q̈c once,
    q̇c ← q̇c + ts q̈c, from the command the arm holds (``hold``), never from
    the measured velocity, with the acceleration clamped to
    ``max_acceleration`` (rad/s², one number or one per joint), its change to
    ``max_jerk`` (rad/s³, optional) and the command to the joints' velocity
    limits (the chain's URDF ``<limit velocity>``, or ``max_velocity``).
    Once the controller faults, ``stop()`` every tick instead ramps the
    command to rest within the same limits (``at_rest``; it takes about
    ``stopping_time`` s). Raises ValueError naming a bad limit or argument
    and ControlFault on a NaN or infinite ``qdd`` or ``qd``."""

    def __new__(
        cls,
        chain: Chain,
        ts: float,
        max_acceleration: float | _Array,
        max_jerk: float | _Array | None = None,
        max_velocity: float | _Array | None = None,
    ) -> VelocityCommand: ...
    def hold(self, qd: _Array) -> None:
        """Start from the velocity command the arm holds now, ``qd`` (n,)
        rad/s (clamped to the velocity limits); the acceleration starts at 0."""

    def update(self, qdd: _Array) -> _Array:
        """The next command (n,) rad/s for the controller's ``qdd`` (n,)
        rad/s², within the limits."""

    def stop(self) -> _Array:
        """One tick of the ramp to rest (n,) rad/s: call it every tick once the
        controller gives no command, until ``at_rest``."""

    @property
    def command(self) -> _Array:
        """The current command, shape (n,), rad/s."""

    @property
    def acceleration(self) -> _Array:
        """The acceleration of the last tick's change of the command, shape
        (n,), rad/s²."""

    @property
    def at_rest(self) -> bool:
        """Whether every joint's command is 0."""

    @property
    def stopping_time(self) -> float:
        """About how long a stop from now takes, s."""

    @property
    def ts(self) -> float:
        """The period ts, s."""

    @property
    def dof(self) -> int:
        """Joint count n."""

@final
class WrenchPipeline:
    """The wrench pipeline of a wrist force/torque sensor: each ``update(raw,
    base_from_tool)`` takes the sensor's raw reading (6,) — the load on its
    tool side, the tool's weight included, in the sensor's axes about its
    origin, N and N·m — and the tool's orientation ⁰Rₙ (3, 3), and returns
    the wrench the controllers read: the environment's wrench on the tool,
    in tool axes about the tool frame's origin. In this order: the bias is
    subtracted (sensor axes), the tool's weight at the current orientation
    (``mass`` kg at ``com``, sensor frame, m; ``gravity`` in the base
    frame), the result moved to the tool frame with the fixed mount
    (``mount_rotation`` ᵗRₛ, ``mount_translation`` ᵗpₛ, m), then low-passed
    at ``cutoff_hz`` (None: no filter) for readings ``ts`` s apart.
    Raises ValueError naming a bad field, ControlFault on a NaN or
    infinite reading or pose (the filter keeps its state)."""

    def __new__(
        cls,
        mount_rotation: _Array | None = None,
        mount_translation: _Array | None = None,
        mass: float = 0.0,
        com: _Array | None = None,
        gravity: _Array | None = None,
        bias: _Array | None = None,
        cutoff_hz: float | None = None,
        ts: float = 0.02,
    ) -> WrenchPipeline: ...
    def update(self, raw: _Array, base_from_tool: _Array) -> _Array:
        """The wrench the controllers read, shape (6,), N and N·m (tool axes,
        about the tool frame's origin), from one ``raw`` reading (6,) with
        the tool at ``base_from_tool`` (3, 3), filtered."""

    def compensate(self, raw: _Array, base_from_tool: _Array) -> _Array:
        """The same wrench, shape (6,), N and N·m, without the filter (and
        without touching its state)."""

    def weight(self, base_from_tool: _Array) -> _Array:
        """The tool's weight as the sensor reads it, shape (6,), N and N·m,
        sensor axes about its origin, at the tool orientation
        ``base_from_tool`` (3, 3)."""

    @property
    def bias(self) -> _Array:
        """The bias, shape (6,), N and N·m, sensor axes; set it to re-tare."""

    @bias.setter
    def bias(self, bias: _Array) -> None:
        """The bias, shape (6,), N and N·m, sensor axes; set it to re-tare."""

    def reset(self) -> None:
        """Forget the filter's state: the next reading passes unfiltered."""

    def retare(self, bias: _Array, phase: str) -> None:
        """Re-tare: take ``bias`` (6,), N and N·m (from a ``Tare``), as the
        sensor's offset, unless the controller's ``phase`` is
        ``"contact"``: then ValueError, as the new bias would step the force
        error and the command (lift off first)."""

@final
class Tare:
    """A bias estimate out of contact: the mean, over ``window`` readings, of
    the raw reading minus the tool's weight at that reading's orientation
    (the arm may move while taring). ``add(pipeline, raw, base_from_tool)``
    returns None until the window is full, then the bias (6,), N and N·m,
    for ``WrenchPipeline.retare``, and starts again."""

    def __new__(cls, window: int) -> Tare: ...
    def add(self, pipeline: WrenchPipeline, raw: _Array, base_from_tool: _Array) -> _Array | None:
        """One reading out of contact; the bias, shape (6,), N and N·m, once
        the window is full, else None."""

    @property
    def count(self) -> int:
        """Readings taken in this window so far."""

def wrench_from_base(wrench: _Array, at: _Array, base_from_tool: _Array, tool_origin: _Array) -> _Array:
    """A wrench (6,) given in the base frame about the point ``at`` (3,) —
    the environment's wrench on the robot — in the controllers' convention:
    tool axes, about the tool frame's origin ``tool_origin`` (3,), with the
    tool at ``base_from_tool`` (3, 3)."""

def pseudo_inverse(a: _Array, tolerance: float = 1e-09) -> tuple[_Array, int]:
    """Moore–Penrose pseudoinverse of ``a``, shape (m, n) with n = 6 or 7
    joints and 1 ≤ m ≤ 8 (or its transpose), with singular values ≤
    ``tolerance`` (absolute; default 1e-9, the hierarchy's) dropped. Returns
    ``(a_pinv, rank)``, ``a_pinv`` of the transposed shape."""

def solve_hierarchy(
    tasks: list[tuple[_Array, _Array] | tuple[_Array, _Array, list[bool]]], tolerance: float = 1e-09
) -> tuple[_Array, list[int]]:
    """The task-priority hierarchy (7)–(8): ``tasks`` is a list of ``(A, b)``
    or ``(A, b, active)`` from the highest priority down, ``A`` of shape
    (m, n) with n = 6 or 7 joints (the same for every task) and m ≤ 8,
    ``b`` of shape (m,), ``active`` m booleans (inactive rows count as zero
    rows); ``tolerance`` as in ``pseudo_inverse``. Returns ``(qdd, ranks)``:
    the solution (n,) and each level's rank."""

def with_jacobian_error(jn: _Array, je: float) -> _Array:
    """``Jn + je S ∘ |Jn|``, eq. (45): the tool Jacobian ``jn`` (6, n), n = 6
    or 7, with a relative error ``je`` (dimensionless, finite) in the fixed
    sign pattern S, as the §7.4 experiment gives the controller."""
