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


class HostStalled(AssertionError):
    """A run's checks failed and its timing shows the host lost time: the
    check's message and the evidence."""


@contextlib.contextmanager
def blamed_on_the_host(evidence: str | Callable[[], str | None] | None) -> Iterator[None]:
    """A failed check (``AssertionError``) inside becomes :class:`HostStalled`
    when `evidence` (how the run's host lost time; a callable is asked at
    the failure, for what the run's records say by then) is not None."""
    try:
        yield
    except AssertionError as e:
        found = evidence() if callable(evidence) else evidence
        if found is None or isinstance(e, HostStalled):
            raise
        raise HostStalled(f"{e}\n(the host lost time in this run: {found})") from e


def until_the_host_keeps_time(attempt: Callable[[], T], tries: int = TRIES) -> T:
    """`attempt()`, run again while it raises :class:`HostStalled` (up to
    `tries` runs, within the session's :data:`BUDGET`); its result. When
    every run stalled, the last one's failure is the test's."""
    for n in range(1, tries + 1):
        try:
            return attempt()
        except HostStalled as e:
            if n == tries or len(_repeated) >= BUDGET:
                raise AssertionError(f"{e}\n(run {n} of {tries}; {len(_repeated)} runs repeated this session)") from e
            _repeated.append(str(e).splitlines()[-1])
            print(f"run {n} failed and the host lost time in it: once more.\n{e}")
    raise AssertionError("unreachable")  # pragma: no cover (tries >= 1)


def repeated() -> list[str]:
    """The evidence of every run repeated so far this session."""
    return list(_repeated)
