"""A Franka through its own protocol (issue 28, first step): `asmc.robots.franka`
drives franka-sim — Franka's wire protocol on MuJoCo, with its motion limits
and communication constraints enforced, on 127.0.0.1, started and stopped
here — with pylibfranka at 1 kHz: the arm moved home, the approach to a
virtual plate, the circle held at −15 N, every cycle counted, a clean
finish; a bad host gives a clear error. The server's environment is made on
first use (`asmc.robots.franka_sim.env_dir`)."""

from __future__ import annotations

import numpy as np
import pytest
from host_timing import blamed_on_the_host, until_the_host_keeps_time

import asmc
from asmc.robots import fr3, franka, franka_sim
from asmc.robots.franka_sim import FrankaSim, port_open
from asmc.sim import Scenario
from asmc.sim.runner import reference_path

#: A server and a client at 1 kHz: run alone (scripts/test runs these after
#: the rest, not beside other tests on the second core).
pytestmark = pytest.mark.realtime


@pytest.fixture
def sim(tmp_path):
    """franka-sim for one test (the CLI's test starts its own)."""
    with FrankaSim(log=tmp_path / "server.log") as server:
        yield server
    assert not port_open(), "franka-sim still listens after the test"


def on_sim(ctl) -> franka.Setup:
    """The setup for franka-sim (its flange is link7's frame)."""
    return franka.Setup.for_controller(ctl, flange=franka_sim.FLANGE)


def controller() -> tuple[asmc.Asmc, asmc.Chain, dict]:
    s = Scenario.load("circle-panda")
    chain = s.build()[0].arm.chain()
    return asmc.Asmc(chain, s.controller_config()), chain, s.reference


def circle_reference(spec: dict):
    """The scenario's reference as `franka.run` takes it, `(t, p0)`, the path
    made from the pose at home on the first call."""
    paths = {}

    def reference(t, p0):
        if "path" not in paths:
            paths["path"] = reference_path(spec, p0)
        return paths["path"](t)

    return reference


def test_a_bad_host_is_a_clear_error():
    ctl, chain, _ = controller()
    with pytest.raises(franka.FrankaError, match=r"could not connect to the Franka at 127\.0\.0\.2"):
        franka.run("127.0.0.2", ctl, chain, lambda t, p0: p0, 1.0, realtime=False)


def timing(run: franka.FrankaRun) -> str:
    """How the 1 kHz cycle went, reported (not asserted: a lost cycle is
    the host's as much as asmc's — franka-sim and this process share two
    cores without a real-time kernel, and on a noisy day the host loses
    50–300 cycles of 20 000 while asmc's own cycle stays at 0.1 ms p50;
    speed is the benchmarks' to measure)."""
    compute = np.array(run.compute) if run.compute else np.zeros(1)
    return (
        f"cycle p50 {1e6 * np.percentile(compute, 50):.0f} µs, p99 {1e6 * np.percentile(compute, 99):.0f} µs, "
        f"max {1e6 * compute.max():.0f} µs; {run.late} late of {run.cycles}, {run.lost} lost, "
        f"{int((compute > franka.CYCLE).sum())} past 1 ms"
    )


def lost_time(run: franka.FrankaRun) -> str | None:
    """How the run's host lost time (tests/host_timing.py), or None: a
    lost cycle. (A run that lost 20 in a row ends in libfranka's
    ``communication_constraints_violation`` reflex; the lateral force on
    the wall read 20.7 N in runs that lost none here, and up to 21.15 N in
    runs that lost 8–32: the controller's tick is then a cycle or more
    late on the robot's clock.)"""
    return timing(run) if run.lost else None


def run_on_sim(sim, duration: float, check, coarse=None, **options) -> tuple[franka.FrankaRun, asmc.Asmc]:
    """`franka.run` of circle-panda against the sim, `check(run, ctl)`
    judging it: run again while it fails in runs that lost time
    (:func:`lost_time`, tests/host_timing.py); `coarse(run, ctl)`, if
    given, judges the last run when every run lost time. The run and its
    controller."""

    def attempt() -> tuple[franka.FrankaRun, asmc.Asmc]:
        ctl, chain, spec = controller()
        run = franka.run(
            sim.host, ctl, chain, circle_reference(spec), duration, realtime=False, setup=on_sim(ctl), **options
        )
        with blamed_on_the_host(lost_time(run), run=(run, ctl)):
            assert run.stop is None, f"{run.stop}\n{sim.tail()}"
            check(run, ctl)
        return run, ctl

    def on_coarse(last) -> tuple[franka.FrankaRun, asmc.Asmc]:
        assert coarse is not None
        run, ctl = last
        assert run.stop is None, f"{run.stop}\n{sim.tail()}"
        coarse(run, ctl)
        return last

    return until_the_host_keeps_time(attempt, when_every_run_lost_time=None if coarse is None else on_coarse)


def test_the_circle_on_a_virtual_plate_at_1_khz(sim):
    def check(run, ctl):
        # 20 s of control (1000 ticks) after the move home, every cycle counted.
        assert len(run.t) == 1000
        assert run.cycles >= 20_000 and run.cycles == len(run.compute)
        # The approach finds the plate 5 mm below; then −15 N is held.
        contact = np.array(run.contact)
        assert contact[250:].all(), f"contact lost at ticks {np.flatnonzero(~contact[250:])[:5] + 250}"
        fz = run.fz_error_rms(ctl.config["targets.fz_ref"], since=5.0)
        assert fz <= 2.0, f"Fz error RMS {fz} N"
        wrench = np.array(run.wrench)
        assert np.abs(wrench[250:, :2]).max() <= ctl.config["targets.fx_max"]

    print(timing(run_on_sim(sim, 20.0, check)[0]))


def test_a_virtual_obstacle_is_yielded_to_within_the_lateral_bound(sim):
    """A wall across the circle 120 mm behind the start (the circle reaches
    160 mm): the inequality rows hold the lateral force at Fmax (20 N)
    while Fz stays held. Read: 20.7 N in runs that lost no cycle (the
    simulation's full-length runs are asserted at Fmax + 0.5 N), so the
    check is Fmax + 1 N; in runs that lost cycles, 20.9–21.15 N (8–32
    lost) and 21.15–21.47 N (167–421 lost, a noisy hour), so when every
    run lost time the last is held to Fmax + 2 N, the wall yielded to
    (without the bound the wall pushes to the 50 N safety stop; with
    Fmax = 22 N, a 2 N regression, it read 22.7 N: the fine check's)."""

    def lateral(run) -> float:
        return float(np.abs(np.array(run.wrench)[np.array(run.contact), :2]).max())

    def within(margin: float):
        def check(run, ctl):
            fmax, read = ctl.config["targets.fx_max"], lateral(run)
            assert fmax - 5.0 < read <= fmax + margin, f"lateral {read:.2f} N, Fmax {fmax:g} N + {margin:g} N"
            fz = run.fz_error_rms(ctl.config["targets.fz_ref"], since=5.0)
            assert fz <= 2.0, f"Fz error RMS {fz:.2f} N"

        return check

    # 8 s: the circle passes the wall from about 3 s on.
    run, _ = run_on_sim(sim, 8.0, within(1.0), coarse=within(2.0), wall=-0.12)
    print(f"lateral {lateral(run):.2f} N read; {timing(run)}")


def test_asmc_robot_franka_sim_records_a_log_that_reads_back(tmp_path, capsys):
    from asmc.robots.cli import main
    from asmc.sim.logs import read

    log = tmp_path / "franka.mcap"
    assert main(["franka", "127.0.0.1", "circle-panda", "--sim", "--duration", "4", "--record", str(log)]) == 0
    out = capsys.readouterr().out
    assert "0 lost" in out or " lost)" in out
    traces, limits, meta = read(log)
    assert len(traces.t) == 200 and meta["robot"] == "franka" and limits.fz_ref == -15.0
    assert np.isfinite(traces.command).all()
    assert not port_open(), "franka-sim left running"
    from asmc.sim.render import render

    video = render(log, tmp_path / "franka.mp4", fps=10, size=(160, 120), start=1.0, end=2.0)
    assert video["frames"] >= 10  # a robot's log renders as a simulated run's


def test_a_server_that_dies_mid_run_is_a_clear_stop_and_a_complete_log(tmp_path):
    import threading

    from asmc.sim.logs import read
    from asmc.sim.runner import limits_of, metadata_of

    s = Scenario.load("circle-panda")
    ctl, chain, spec = controller()
    log = tmp_path / "dies.mcap"
    recorder = asmc.Recorder(str(log), metadata_of(s, s.controller_config(), limits_of(s, ctl)), chain=chain)
    reference = circle_reference(spec)

    with FrankaSim(log=tmp_path / "server.log") as sim:
        # Killed during the control (the move home takes about 4 s).
        killer = threading.Timer(6.5, sim.process.kill)
        killer.start()
        run = franka.run(sim.host, ctl, chain, reference, 20.0, realtime=False, recorder=recorder, setup=on_sim(ctl))
        killer.join()
    recorder.log(run.t[-1], "error", f"stopped: {run.stop}")
    recorder.close()
    assert run.stop is not None and "NetworkException" in run.stop and "Timeout" in run.stop, run.stop
    assert 10 < len(run.t) < 1000
    traces, _, _ = read(log)
    assert len(traces.t) == len(run.t)  # every tick the controller ran is in the log
    assert any("NetworkException" in f for f in traces.faults), traces.faults


def test_asmc_robot_refuses_a_scenario_of_another_arm(capsys):
    from asmc.robots.cli import main

    assert main(["franka", "127.0.0.1", "circle"]) == 2
    assert "a sawyer scenario" in capsys.readouterr().err


def test_the_setup_is_checked_at_rest_and_the_robots_estimate_is_a_wrench_source(sim):
    """The URDF's tool against the tool pose the robot reports: with the
    real arm's flange (``panda_link8``) franka-sim's ``O_T_EE`` is 107 mm
    off (it reports link7 as the flange), and the run is refused before
    any motion. With its own flange the frames agree, and with the robot's
    estimate as the source (franka-sim's is zero) the controller reads
    that zero and stays in its approach."""
    ctl, chain, spec = controller()
    with pytest.raises(franka.FrankaError, match=r"107\.0 mm .*\(Setup\.flange"):
        franka.run(sim.host, ctl, chain, lambda t, p0: p0, 1.0, realtime=False)
    run = franka.run(
        sim.host, ctl, chain, circle_reference(spec), 1.0, realtime=False, setup=on_sim(ctl), wrench="estimated"
    )
    assert run.stop is None, f"{run.stop}\n{sim.tail()}"
    assert len(run.t) == 50 and not any(run.contact)
    np.testing.assert_array_equal(np.array(run.wrench), 0.0)


def test_the_robots_model_is_the_urdfs_and_a_joint_driven_to_its_stop_keeps_the_fcis_envelope(sim):
    """Joint 7 pushed towards its stop at full acceleration through
    `franka.Command`, franka-sim's motion limits enforced: it slows inside
    the FR3's position-dependent velocity limit and stops short of the
    stop, the motion finishing cleanly (without the envelope this is
    ``joint_motion_generator_velocity_limits_violation``: measured while
    writing this test)."""
    import pylibfranka as pf

    ctl, chain, _ = controller()
    robot = pf.Robot(sim.host, pf.RealtimeConfig.kIgnore)
    # First the robot's own model against the URDF's (libfranka's Jacobian
    # from the URDF franka-sim serves): equal, and a chain one link short
    # is found.
    setup = on_sim(ctl)
    state = setup.apply(robot)
    model = robot.load_model()
    assert franka.check_model(model, state, setup.flange_chain()) < 1e-9
    urdf = franka_sim._panda_urdf()
    with pytest.raises(franka.FrankaError, match=r"differs from the URDF's by 0\.107"):
        franka.check_model(model, state, asmc.Chain.from_urdf(str(urdf), "panda_link0", "panda_link7"))
    start = np.array(state.q)
    del robot  # (the connection closed: each push below makes its own)

    def push() -> tuple[float, np.ndarray]:
        """Joint 7 pushed for 2.5 s from `start` (moved back there first:
        a run before may have left it at its stop), then the ramp to rest:
        the fastest velocity commanded, and where the joint came to rest."""
        robot = pf.Robot(sim.host, pf.RealtimeConfig.kIgnore)
        setup.apply(robot)
        active = robot.start_joint_velocity_control(pf.ControllerMode.JointImpedance)
        cmd, home = franka.Command(chain), franka.FrankaRun()
        qdd = np.zeros(7)
        qdd[6] = 100.0
        fastest, q, lost = 0.0, start, 0
        try:
            franka._move_home(active, cmd, start, home)
            lost = home.lost
            for n in range(2500):
                state, period = active.readOnce()
                q, cycles = np.array(state.q), franka.cycles_elapsed(period)
                lost += cycles - 1
                # On by as many cycles as the robot's clock moved (lost cycles too).
                v = cmd.update(q, qdd, cycles) if n >= franka.START_HOLD else cmd.velocity
                fastest = max(fastest, float(v[6]))
                active.writeOnce(pf.JointVelocities(v.tolist()))
            while True:  # the ramp to rest, then motion_finished
                _, period = active.readOnce()
                lost += franka.cycles_elapsed(period) - 1
                v = cmd.stop(franka.cycles_elapsed(period))
                out = pf.JointVelocities(v.tolist())
                out.motion_finished = cmd.at_rest
                active.writeOnce(out)
                if cmd.at_rest:
                    break
        except Exception as e:  # a reflex: the host's when cycles were lost
            with blamed_on_the_host(f"{lost} cycles lost" if lost else None):
                raise AssertionError(f"{type(e).__name__}: {e}\n{sim.tail()}") from e
        finally:
            robot.stop()
        return fastest, q

    fastest, q = until_the_host_keeps_time(push)
    stop = min(chain.upper_limits[6], fr3.POSITION[6, 1])
    assert fastest > 1.5, fastest  # it did move fast first
    assert stop - 0.2 < q[6] < stop - franka.STOP_CLEARANCE, (q[6], stop)
