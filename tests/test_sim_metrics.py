"""Metrics computed from traces (the parts no run-level test pins down)."""

from __future__ import annotations

import numpy as np
import pytest

from asmc.sim.metrics import ROWS, Limits, Traces, metrics


def test_settled_weights_are_the_mean_over_the_second_half():
    n = 10
    t = 0.02 * np.arange(n)
    weights = np.tile(np.arange(n, dtype=float)[:, None], (1, len(ROWS)))  # 0, 1, … 9 in every row
    z6, z5 = np.zeros((n, 6)), np.zeros((n, len(ROWS)))
    m = metrics(Traces(t, z6, z6, z6, weights, z5, z5, z5.astype(bool)), Limits(settle=0.0))
    assert m["settled_weights"] == pytest.approx(dict.fromkeys(ROWS, 7.0))  # mean of 5 … 9
    assert m["final_weights"] == pytest.approx(dict.fromkeys(ROWS, 9.0))
    weights[3] = 20.0  # a peak mid-run: what `peak_weights` holds against the cap
    peak = metrics(Traces(t, z6, z6, z6, weights, z5, z5, z5.astype(bool)), Limits(settle=0.0))["peak_weights"]
    assert peak == pytest.approx(dict.fromkeys(ROWS, 20.0))
    weights[3] = 3.0
    # the trend over the second half: (mean of 7 … 9) − (mean of 5, 6), over 7
    assert m["weights_trend"] == pytest.approx(dict.fromkeys(ROWS, (8.0 - 5.5) / 7.0))


def test_a_settled_gain_has_no_trend():
    n = 400
    t = 0.02 * np.arange(n)
    weights = 0.3 + 0.01 * np.tile(np.sin(np.arange(n) * 0.7)[:, None], (1, len(ROWS)))
    z6, z5 = np.zeros((n, 6)), np.zeros((n, len(ROWS)))
    m = metrics(Traces(t, z6, z6, z6, weights, z5, z5, z5.astype(bool)), Limits(settle=0.0))
    assert max(abs(v) for v in m["weights_trend"].values()) < 0.01


def test_the_lateral_peak_is_the_larger_of_fx_and_fy():
    t = np.array([0.0, 0.02, 0.04])
    wrench = np.array([[3.0, -1.0, -15, 0, 0, 0], [-7.0, 2.0, -15, 0, 0, 0], [1.0, 6.5, -15, 0, 0, 0]])
    z6, z5 = np.zeros((3, 6)), np.zeros((3, len(ROWS)))
    m = metrics(Traces(t, wrench, z6, z6, z5, z5, z5, z5.astype(bool)), Limits(settle=0.0))
    assert (m["max_abs_fx"], m["max_abs_fy"], m["max_abs_lateral"]) == (7.0, 6.5, 7.0)
