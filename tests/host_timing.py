"""The real-time tests on a shared host: a run whose checks fail while its
own timing shows that the host lost time (a lost 1 kHz cycle, a late
robot cycle, a late controller tick) is run again; a failure in a run that
kept time fails at once, and so does one that failed in every run.

Why: these tests run a server and a client at 1 kHz (franka-sim), or a
robot and a node over DDS, on two cores without a real-time kernel. On a
loaded CI host the processes are descheduled for 10–40 ms now and then
(measured: 87 cycles of 6 867 lost in one Franka run; a joint state 39 ms
old at a node with a 20 ms limit), and what a robot does about that — a
``communication_constraints_violation`` reflex, a stale-stream stop, a
force peak a tick late — is right for the robot and says nothing about
asmc. A run that kept time is judged as it came.

The runs repeated in one pytest session are capped (:data:`BUDGET`: each
costs its run's time, and CI has 20 minutes), and every repeat is printed
with its evidence.

Where a check is fine-grained enough that a host losing time in every run
moves it (the Franka wall's lateral force: 20.7 N in runs that lost no
cycle, 21.15–21.47 N in runs that lost 167–421 in a noisy hour), a test
may give a coarser check for that case (``when_every_run_lost_time``):
the last run must then pass it, and the fine check is reported as not
judged. Without one, a test fails when every run lost time.

Example::

    def attempt():
        run = franka.run(...)
        with blamed_on_the_host(lost_cycles(run)):
            assert run.stop is None
        return run

    run = until_the_host_keeps_time(attempt)
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from typing import TypeVar

T = TypeVar("T")

#: Runs (of any test) repeated in one session, at most.
BUDGET = 4
#: Runs of one test, at most.
TRIES = 3
_repeated: list[str] = []
_not_judged: list[str] = []


class HostStalled(AssertionError):
    """A run's checks failed and its timing shows the host lost time: the
    check's message and the evidence, and the run (:func:`blamed_on_the_host`'s
    `run`) for a coarser check."""

    def __init__(self, message: str, run: object = None):
        super().__init__(message)
        self.run = run


@contextlib.contextmanager
def blamed_on_the_host(evidence: str | Callable[[], str | None] | None, run: object = None) -> Iterator[None]:
    """A failed check (``AssertionError``) inside becomes :class:`HostStalled`
    (carrying `run`) when `evidence` (how the run's host lost time; a
    callable is asked at the failure, for what the run's records say by
    then) is not None."""
    try:
        yield
    except AssertionError as e:
        found = evidence() if callable(evidence) else evidence
        if found is None or isinstance(e, HostStalled):
            raise
        raise HostStalled(f"{e}\n(the host lost time in this run: {found})", run) from e


def until_the_host_keeps_time(
    attempt: Callable[[], T], tries: int = TRIES, when_every_run_lost_time: Callable[[object], T] | None = None
) -> T:
    """`attempt()`, run again while it raises :class:`HostStalled` (up to
    `tries` runs, within the session's :data:`BUDGET`); its result. When
    every run stalled, the last one's failure is the test's, or, given
    `when_every_run_lost_time`, what it returns for the last run (its
    coarser check must pass; the fine one is reported as not judged)."""
    for n in range(1, tries + 1):
        try:
            return attempt()
        except HostStalled as e:
            last = n == tries or len(_repeated) >= BUDGET
            if last and when_every_run_lost_time is not None and e.run is not None:
                _not_judged.append(str(e).replace("\n", " "))
                print(f"the host lost time in every run: the fine check not judged, the coarse one on run {n}.\n{e}")
                return when_every_run_lost_time(e.run)
            if last:
                raise AssertionError(f"{e}\n(run {n} of {tries}; {len(_repeated)} runs repeated this session)") from e
            _repeated.append(str(e).splitlines()[-1])
            print(f"run {n} failed and the host lost time in it: once more.\n{e}")
    raise AssertionError("unreachable")  # pragma: no cover (tries >= 1)


def repeated() -> list[str]:
    """The evidence of every run repeated so far this session."""
    return list(_repeated)


def not_judged() -> list[str]:
    """The fine checks left unjudged this session (every run lost time),
    each with its last run's failure and evidence."""
    return list(_not_judged)
