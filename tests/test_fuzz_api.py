"""The Python API fuzz harness (tests/fuzz_api.py), bounded: the committed
corpus (tests/fuzz_corpus/: seeds, and what atheris found and was kept),
then random byte strings. Every failure must be a typed exception."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzz_api

CORPUS = sorted((Path(__file__).resolve().parent / "fuzz_corpus").iterdir())


def test_the_corpus_covers_every_api_area():
    assert {p.read_bytes()[0] % 5 for p in CORPUS} == set(range(5))


@pytest.mark.parametrize("path", CORPUS, ids=lambda p: p.name)
def test_the_committed_corpus_passes(path):
    fuzz_api.one_input(path.read_bytes())


def test_the_corpus_ticks_reach_the_control_law():
    """At least half of the corpus' ticks give a command, and one input
    carries a controller's state through more than 50 accepted ticks (of
    its 60)."""
    fuzz_api.TickStats.clear()
    for path in CORPUS:
        fuzz_api.one_input(path.read_bytes())
    s = fuzz_api.TickStats
    assert s.ticks > 100 and 2 * s.accepted >= s.ticks, (s.accepted, s.ticks)
    assert s.carried > 50, s.carried


def test_random_inputs_raise_only_typed_errors():
    rng = np.random.default_rng(5)
    for i in range(300):
        data = rng.integers(0, 256, int(rng.integers(0, 4000)), dtype=np.uint8).tobytes()
        fuzz_api.one_input(bytes([i % 5]) + data)


def test_the_harness_finds_a_panic():
    """It re-raises what is not a typed error (the check cannot pass
    vacuously): a `BaseException` the way PyO3 raises a Rust panic."""

    class PanicLike(BaseException):
        pass

    def boom(_b):
        raise PanicLike

    original = fuzz_api._linear_algebra
    fuzz_api._linear_algebra = boom
    try:
        with pytest.raises(PanicLike):
            fuzz_api.one_input(bytes([3]))
    finally:
        fuzz_api._linear_algebra = original
