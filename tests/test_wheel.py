"""The wheel `scripts/test` built (`target/wheels/`): one abi3 wheel that
installs, without a Rust toolchain, on every CPython from 3.10 found here
(on PATH as `python3.X`, or under pyenv), each in a fresh virtual
environment, and runs a controller tick there. The versions that must be
found are `$ASMC_WHEEL_PYTHONS` (`scripts/test` asks for 3.10–3.13): a
missing one fails, so one interpreter cannot stand for all.

`ASMC_WHEELS=DIR pytest tests/test_wheel.py` tests the wheel in DIR instead,
e.g. the manylinux2014 one `scripts/wheel` builds into `target/dist`."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
WHEELS = sorted(Path(os.environ.get("ASMC_WHEELS", ROOT / "target" / "wheels")).glob("asmc-*.whl"))

TICK = """
import sys, numpy as np, asmc
chain = asmc.Chain.from_urdf(sys.argv[1], "right_arm_base_link", "tool_tip")
cfg = asmc.AsmcConfig.sawyer()
ctl = asmc.Asmc(chain, cfg)
q = np.array(cfg["posture.q0"])
qdd, d = ctl.step(q, np.zeros(7), np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0]), chain.kinematics(q).pose_vector)
assert np.isfinite(qdd).all() and d.phase == "approach"
if sys.version_info < (3, 11):  # the simulation says what it needs (its dependencies are not installed here)
    try:
        import asmc.sim
    except ImportError as e:
        assert "needs Python 3.11" in str(e), e
    else:
        raise AssertionError("asmc.sim imported on " + sys.version)
print("ok", sys.version_info[0], sys.version_info[1], asmc._core.__file__.rsplit("/", 1)[-1])
"""


def _interpreters() -> dict[int, str]:
    """CPython 3.10 and later that run here, by minor version."""
    root = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv"))
    found: dict[int, str] = {sys.version_info[1]: sys.executable}
    for minor in range(10, 20):
        candidates = [
            shutil.which(f"python3.{minor}"),
            *map(str, sorted(root.glob(f"versions/3.{minor}.*/bin/python3"))),
        ]
        for c in candidates:
            if minor in found or not c:
                continue
            ok = subprocess.run([c, "-c", "import venv, ensurepip"], capture_output=True, check=False)
            if ok.returncode == 0:
                found[minor] = c
    return found


def required() -> list[int]:
    """The minor versions the wheel must be tested on: ``$ASMC_WHEEL_PYTHONS``
    (``scripts/test`` sets "3.10 3.11 3.12 3.13"), else the running one."""
    spec = os.environ.get("ASMC_WHEEL_PYTHONS", "").split()
    if not spec:
        return [sys.version_info[1]]
    minors = []
    for v in spec:
        major, _, minor = v.partition(".")
        assert major == "3" and minor.isdigit(), f"ASMC_WHEEL_PYTHONS: {v!r} is not 3.N"
        minors.append(int(minor))
    return minors


def test_every_required_interpreter_is_here():
    missing = sorted(set(required()) - set(_interpreters()))
    assert not missing, (
        f"no CPython {', '.join(f'3.{m}' for m in missing)} with venv and ensurepip here "
        "(ASMC_WHEEL_PYTHONS asks for them)"
    )


def test_one_abi3_wheel_was_built():
    assert len(WHEELS) == 1, f"expected one wheel in target/wheels (scripts/test builds it), found {WHEELS}"
    name = WHEELS[0].name
    assert "-cp310-abi3-" in name, name


@pytest.mark.parametrize("minor", sorted(set(required()) | set(_interpreters())))
def test_the_wheel_installs_and_runs_on_each_cpython(tmp_path, minor):
    python = _interpreters().get(minor)
    assert python, f"CPython 3.{minor} is required (ASMC_WHEEL_PYTHONS) but not found"
    venv = tmp_path / "venv"
    subprocess.run([python, "-m", "venv", str(venv)], check=True)
    pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    subprocess.run([*pip, "--no-deps", str(WHEELS[0])], check=True)
    subprocess.run([*pip, "numpy"], check=True)  # all `import asmc` needs
    done = subprocess.run(
        [str(venv / "bin" / "python"), "-c", TICK, str(ROOT / "urdf" / "sawyer.urdf")],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,  # not the checkout: the installed package, not python/
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[:3] == ["ok", "3", str(minor)], done.stdout
    assert "abi3" in done.stdout, done.stdout  # the stable-ABI extension, not a per-version build
