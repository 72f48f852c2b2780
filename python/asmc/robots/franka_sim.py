"""``franka-sim`` (PyPI), a server of Franka's protocol (libfranka 0.21, wire
protocol 10) on MuJoCo, with Franka's motion limits and communication
constraints: a Franka to test against without one.

It pins ``numpy==1.26.4`` and ``mujoco<3.3`` (asmc runs NumPy 2 and MuJoCo 4),
so it lives in an environment of its own, as a robot is a machine of its
own: a venv made on first use and reused after, at :func:`env_dir`
(``$ASMC_FRANKA_SIM_ENV``, default ``~/.cache/asmc/franka-sim-VERSION``).
The arm is the project's Panda: its MJCF is written by that environment's
MuJoCo from ``urdf/panda.urdf`` (``asmc/data/franka_sim/mjcf.py``: no collisions
between the simplified links, a real arm's joint armature). The server binds
127.0.0.1 only (``asmc/data/franka_sim/server.py``). Both helper scripts run with
``python -P`` (no script directory on the path).

Example::

    from asmc.robots.franka_sim import FrankaSim

    with FrankaSim() as sim:   # made on first use; stopped on leaving, also on error
        ...                    # connect pylibfranka to sim.host
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

#: The franka-sim release the project is tested with.
VERSION = "1.1.7"
#: Franka's command port (libfranka connects to it; it cannot be changed).
COMMAND_PORT = 1337
#: The URDF link franka-sim reports as the flange: it publishes ``O_T_EE``
#: as ``link7``'s pose composed with ``F_T_EE`` (``mujoco_franka_sim.py``,
#: ``ee_body``), where a real arm's flange is 0.107 m further along
#: (``panda_link8``). Give it to :meth:`asmc.robots.franka.Setup.for_controller`.
FLANGE = "panda_link7"
#: The scripts franka-sim's own Python runs (not modules of asmc: they
#: import franka-sim's packages).
_SCRIPTS = Path(__file__).resolve().parents[1] / "data" / "franka_sim"


class FrankaSimError(RuntimeError):
    """franka-sim could not be set up or started; the message says why."""


def env_dir() -> Path:
    """Where franka-sim's environment lives."""
    default = Path.home() / ".cache" / "asmc" / f"franka-sim-{VERSION}"
    return Path(os.environ.get("ASMC_FRANKA_SIM_ENV", default))


def _python(env: Path) -> Path:
    return env / "bin" / "python"


def ensure_env(quiet: bool = True) -> Path:
    """franka-sim's Python, its environment made first if it is not there
    (``python -m venv`` and ``pip install franka-sim==VERSION``: about 15 s
    and 80 MB from PyPI)."""
    env = env_dir()
    python = _python(env)
    marker = env / ".asmc-ready"
    if marker.is_file() and python.is_file():
        return python
    env.parent.mkdir(parents=True, exist_ok=True)
    q = ["-q"] if quiet else []
    try:
        subprocess.run([sys.executable, "-m", "venv", "--clear", str(env)], check=True, capture_output=quiet)
        subprocess.run(
            [str(python), "-m", "pip", "install", *q, "--disable-pip-version-check", f"franka-sim=={VERSION}"],
            check=True,
            capture_output=quiet,
        )
    except subprocess.CalledProcessError as e:
        out = (e.stderr or b"").decode(errors="replace")[-2000:] if quiet else ""
        raise FrankaSimError(f"could not make franka-sim's environment at {env}: {e}\n{out}") from None
    marker.write_text(VERSION + "\n")
    return python


def write_mjcf(out: Path, urdf: Path | None = None) -> Path:
    """The Panda's MJCF for franka-sim at `out`, written by its MuJoCo."""
    python = ensure_env()
    urdf = urdf or _panda_urdf()
    r = subprocess.run(
        [str(python), "-P", str(_SCRIPTS / "mjcf.py"), str(urdf), str(out)], capture_output=True, text=True
    )
    if r.returncode != 0:
        raise FrankaSimError(f"could not write the MJCF from {urdf}: {r.stderr[-2000:]}")
    return out


def _panda_urdf() -> Path:
    """The project's Panda URDF (the package's copy)."""
    from asmc.sim import arms

    return Path(arms.load("panda").urdf)


def port_open(host: str = "127.0.0.1", port: int = COMMAND_PORT) -> bool:
    """Whether something accepts connections at `host`:`port`."""
    with socket.socket() as s:
        s.settimeout(0.2)
        return s.connect_ex((host, port)) == 0


class FrankaSim:
    """franka-sim on 127.0.0.1, as a context manager: started on entry (its
    environment and the Panda's MJCF made first if needed), stopped on exit,
    also on an error. Its log goes to ``log`` (default: beside the MJCF in
    the environment)."""

    host = "127.0.0.1"

    def __init__(self, log: Path | None = None, startup: float = 60.0):
        self.log_path = log
        self.startup = startup
        self.process: subprocess.Popen | None = None

    def __enter__(self) -> FrankaSim:
        self.start()
        return self

    def __exit__(self, *_exc: object) -> None:
        self.stop()

    def start(self) -> None:
        if port_open(self.host):
            raise FrankaSimError(
                f"something already listens on {self.host}:{COMMAND_PORT} (another franka-sim or a robot?)"
            )
        python = ensure_env()
        env = env_dir()
        mjcf = write_mjcf(env / "panda.xml")
        self.log_path = self.log_path or env / "server.log"
        log = open(self.log_path, "w")  # the process keeps it
        self.process = subprocess.Popen(
            [str(python), "-P", str(_SCRIPTS / "server.py")],
            stdout=log,
            stderr=subprocess.STDOUT,
            env={**os.environ, "FR3_MJCF": str(mjcf)},
            start_new_session=True,
        )
        log.close()
        deadline = time.monotonic() + self.startup
        while not port_open(self.host):
            if self.process.poll() is not None:
                raise FrankaSimError(f"franka-sim exited at start ({self.process.returncode}): {self.tail()}")
            if time.monotonic() > deadline:
                self.stop()
                raise FrankaSimError(f"franka-sim did not listen within {self.startup:g} s: {self.tail()}")
            time.sleep(0.1)

    def stop(self) -> None:
        """Stop the server (SIGTERM, then SIGKILL after 10 s)."""
        p, self.process = self.process, None
        if p is None or p.poll() is not None:
            return
        p.terminate()
        try:
            p.wait(10.0)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(5.0)

    def tail(self, lines: int = 20) -> str:
        """The end of the server's log."""
        if self.log_path is None or not Path(self.log_path).is_file():
            return ""
        return "\n".join(Path(self.log_path).read_text(errors="replace").splitlines()[-lines:])
