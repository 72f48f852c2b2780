"""asmc: adaptive sliding-mode force control for robot arms in surface contact.

The controllers and kinematics are the Rust crate ``asmc-core``; this package
binds them (``asmc._core``). Conventions (frames, units, the RPY order, the
wrench of the environment on the tool, ``Fz,ref < 0`` for pressing) are those
of ``asmc-core``'s documentation.

Example::

    import numpy as np
    import asmc

    chain = asmc.Chain.from_urdf("urdf/sawyer.urdf", "right_arm_base_link", "tool_tip")
    config = asmc.AsmcConfig.sawyer()
    ctl = asmc.Asmc(chain, config)
    q = np.array(config["posture.q0"])
    qd = np.zeros(7)
    pose = chain.kinematics(q).pose_vector
    qdd, diag = ctl.step(q, qd, np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0]), pose)
    # A velocity-controlled arm takes q̈c integrated once, within its limits:
    command = asmc.VelocityCommand(chain, ctl.ts, max_acceleration=5.0)
    qd_command = command.update(qdd)
"""

from asmc import config_keys as _config_keys
from asmc._core import (
    Admittance,
    AdmittanceConfig,
    Asmc,
    AsmcConfig,
    AsmcError,
    Calibration,
    Chain,
    ChainError,
    ControlFault,
    Diagnostics,
    DiagnosticsTable,
    Driver,
    Kinematics,
    Recorder,
    Tare,
    VelocityCommand,
    WrenchPipeline,
    pseudo_inverse,
    solve_hierarchy,
    with_jacobian_error,
    wrench_from_base,
)

# help() and IDEs show every key of the configs: the table of
# asmc.config_keys, below what the bindings say of the class.
AsmcConfig.__doc__ = f"{(AsmcConfig.__doc__ or '').rstrip()}\n\n{_config_keys.docstring('asmc')}"
AdmittanceConfig.__doc__ = f"{(AdmittanceConfig.__doc__ or '').rstrip()}\n\n{_config_keys.docstring('admittance')}"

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
