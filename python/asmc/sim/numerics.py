"""What a run's last bits depend on besides the scenario: the versions of
MuJoCo and NumPy, and the kernel OpenBLAS (NumPy's BLAS) picked for the CPU.

A run is deterministic on one machine (the same scenario and seed give the
same traces, bit for bit, whatever its speed), but not across CPUs. NumPy's
matrix products in the simulation's sensor model go through OpenBLAS,
which picks its kernel for the CPU at run time (or takes the one named by
``OPENBLAS_CORETYPE``), and kernels round sums differently. Measured, a
30 s `obstacle-mid` (Fz error RMS): 1.9919517644703935 N with the
``Haswell`` kernel (AVX2: what an AMD Zen also gets), 1.9919517644562716 N
with ``SkylakeX`` (AVX-512), 1.991951764485156 N with ``Sandybridge``; the
sliding mode's chatter is chaotic, so over a long run such differences grow
to the spread a MuJoCo version moves the numbers by. The machines this
project's results come from set ``OPENBLAS_CORETYPE=Haswell``.

:func:`provenance` names all three; the runs' logs
(:func:`asmc.sim.runner.metadata_of`) and `scripts/snapshot` keep it.
"""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco
import numpy as np

#: blas_core()'s answer, once found (OpenBLAS picks its kernel once, at load).
_found: list[str | None] = []


def blas_core() -> str | None:
    """The kernel NumPy's OpenBLAS runs on this CPU (``"Haswell"``,
    ``"SkylakeX"``, …), or None where NumPy's BLAS is not the OpenBLAS its
    wheels bundle."""
    if not _found:
        _found.append(_blas_core())
    return _found[0]


def _blas_core() -> str | None:
    here = os.path.dirname(np.__file__)
    for path in sorted(glob.glob(os.path.join(here, os.pardir, "numpy.libs", "*openblas*"))):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename"):
            get = getattr(lib, name, None)
            if get is not None:
                get.restype = ctypes.c_char_p
                core = get()
                return core.decode() if core else None
    return None


def provenance() -> dict[str, str]:
    """MuJoCo's and NumPy's versions and OpenBLAS's kernel
    (``"unknown"`` if not found): what a run's last bits depend on."""
    return {"mujoco": mujoco.__version__, "numpy": np.__version__, "blas_core": blas_core() or "unknown"}
