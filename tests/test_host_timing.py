"""tests/host_timing.py: a real-time test's run is repeated only when it
failed and the host lost time in it, within the session's budget."""

from __future__ import annotations

import host_timing
import pytest
from host_timing import HostStalled, blamed_on_the_host, until_the_host_keeps_time


@pytest.fixture(autouse=True)
def fresh_budget(monkeypatch):
    monkeypatch.setattr(host_timing, "_repeated", [])
    monkeypatch.setattr(host_timing, "_not_judged", [])


def attempts(outcomes: list[str | None]):
    """An attempt that fails its check in turn with each outcome's evidence
    (None: no evidence; "pass": passes), counting its calls."""
    calls = []

    def attempt():
        calls.append(1)
        outcome = outcomes[len(calls) - 1]
        if outcome == "pass":
            return len(calls)
        with blamed_on_the_host(outcome, run=f"run {len(calls)}"):
            raise AssertionError("the check")

    return attempt, calls


def test_a_run_that_passes_is_run_once():
    attempt, calls = attempts(["pass"])
    assert until_the_host_keeps_time(attempt) == 1 and len(calls) == 1


def test_a_failure_in_a_run_that_kept_time_fails_at_once():
    attempt, calls = attempts([None, "pass"])
    with pytest.raises(AssertionError, match="the check") as e:
        until_the_host_keeps_time(attempt)
    assert not isinstance(e.value, HostStalled) and len(calls) == 1


def test_a_failure_in_a_run_that_lost_time_is_run_again():
    attempt, _calls = attempts(["12 cycles lost", "pass"])
    assert until_the_host_keeps_time(attempt) == 2
    assert host_timing.repeated() == ["(the host lost time in this run: 12 cycles lost)"]


def test_a_failure_in_every_run_fails_with_the_last_ones_evidence():
    attempt, calls = attempts(["a", "b", "c", "pass"])
    with pytest.raises(AssertionError, match=r"the check\n\(the host lost time in this run: c\)\n\(run 3 of 3") as e:
        until_the_host_keeps_time(attempt, tries=3)
    assert not isinstance(e.value, HostStalled) and len(calls) == 3


def test_a_failure_after_one_that_lost_time_is_judged_as_it_came():
    attempt, calls = attempts(["lost", None, "pass"])
    with pytest.raises(AssertionError, match=r"the check$"):
        until_the_host_keeps_time(attempt)
    assert len(calls) == 2


def test_the_session_repeats_no_more_runs_than_its_budget():
    for _ in range(host_timing.BUDGET):
        attempt, _calls = attempts(["lost", "pass"])
        until_the_host_keeps_time(attempt)
    attempt, calls = attempts(["lost", "pass"])
    with pytest.raises(AssertionError, match=rf"{host_timing.BUDGET} runs repeated this session"):
        until_the_host_keeps_time(attempt)
    assert len(calls) == 1


def test_an_error_that_is_not_a_failed_check_is_never_blamed_on_the_host():
    with pytest.raises(ValueError), blamed_on_the_host("lost"):
        raise ValueError("a bug")


def test_the_evidence_can_be_asked_for_at_the_failure():
    found = []
    with pytest.raises(HostStalled, match="a stall seen late"), blamed_on_the_host(lambda: (found or [None])[0]):
        found.append("a stall seen late")
        raise AssertionError("the check")
    with pytest.raises(AssertionError) as e, blamed_on_the_host(lambda: None):
        raise AssertionError("the check")
    assert not isinstance(e.value, HostStalled)


def test_when_every_run_lost_time_the_coarse_check_judges_the_last_run():
    attempt, calls = attempts(["a", "b", "c"])
    result = until_the_host_keeps_time(attempt, when_every_run_lost_time=lambda run: f"coarse on {run}")
    assert result == "coarse on run 3" and len(calls) == 3
    assert len(host_timing.not_judged()) == 1 and "c)" in host_timing.not_judged()[0]


def test_a_coarse_check_that_fails_is_the_tests_failure():
    def coarse_fails(run):
        raise AssertionError(f"coarse failed on {run}")

    attempt, _calls = attempts(["a", "b", "c"])
    with pytest.raises(AssertionError, match="coarse failed on run 3"):
        until_the_host_keeps_time(attempt, when_every_run_lost_time=coarse_fails)


def test_a_run_that_kept_time_and_failed_never_reaches_the_coarse_check():
    attempt, _calls = attempts(["a", None])
    with pytest.raises(AssertionError, match=r"the check$"):
        until_the_host_keeps_time(attempt, when_every_run_lost_time=lambda run: run)
