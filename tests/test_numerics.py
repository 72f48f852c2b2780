"""What a run's last bits depend on (asmc.sim.numerics): OpenBLAS's kernel
is named, and the logs keep it; a run is the same bit for bit under one
kernel and moves in its last bits under another (the sensor model's
matrix products go through NumPy's BLAS)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from asmc.sim import Scenario, run
from asmc.sim.logs import read
from asmc.sim.numerics import blas_core, provenance

#: A short run's Fz error RMS and a hash of its traces, as JSON.
RUN = """
import hashlib, json
from asmc.sim import Scenario, run
from asmc.sim.numerics import blas_core
r = run(Scenario.load("obstacle-mid", {"duration": 12.0}))
print(json.dumps([blas_core(), r.metrics()["fz_error_rms"], hashlib.sha256(r.traces.wrench.tobytes()).hexdigest()]))
"""


def under(core: str) -> tuple[str, float, str]:
    env = os.environ | {"OPENBLAS_CORETYPE": core}
    out = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True, check=True)
    name, rms, digest = json.loads(out.stdout.strip().splitlines()[-1])
    return name, rms, digest


def test_the_kernel_is_named_and_each_log_keeps_what_its_bits_depend_on(tmp_path):
    core = blas_core()
    assert isinstance(core, str) and core, core  # NumPy's wheels bundle OpenBLAS
    p = provenance()
    assert set(p) == {"mujoco", "numpy", "blas_core"} and p["blas_core"] == core
    run(Scenario.load("circle", {"duration": 0.5}), record=tmp_path / "c.mcap")
    _, _, meta = read(tmp_path / "c.mcap")
    assert {k: meta[k] for k in p} == p


def test_one_kernel_gives_the_same_bits_and_another_moves_the_last_ones():
    # Measured (MuJoCo 4.2, 12 s): the two kernels' RMS agree to ~1e-11
    # relative, their traces differ.
    haswell, again, sandy = under("Haswell"), under("Haswell"), under("Sandybridge")
    assert haswell[0] == "Haswell" and sandy[0] == "Sandybridge"
    assert haswell == again  # deterministic under one kernel, across processes
    assert haswell[2] != sandy[2]  # the kernel's rounding reaches the closed loop
    assert sandy[1] == pytest.approx(haswell[1], rel=1e-6)  # in the last bits only (12 s of chaos)
