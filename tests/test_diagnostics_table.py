"""`asmc.DiagnosticsTable`: a run's diagnostics kept tick by tick, the same
values as the `Diagnostics` getters bit for bit, for both controllers;
its docstring's example runs; a full table and a bad capacity are
refused by name."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import asmc
from asmc.sim import arms

FIELDS = ("wrench", "pose", "weights", "gains", "sigma", "phi", "active_work")


def ticks(ctl, chain, n: int):
    """`n` ticks from the approach into contact, each with other inputs."""
    rng = np.random.default_rng(3)
    q = np.array(asmc.AsmcConfig.sawyer()["posture.q0"])
    p = chain.kinematics(q).pose_vector
    for k in range(n):
        fz = -2.0 if k < 5 else -15.0 + rng.normal()  # out of contact, then in it
        w = np.array([rng.normal(), rng.normal(), fz, 0.01 * rng.normal(), 0.01 * rng.normal(), 0.0])
        yield ctl.step(q + 1e-4 * k, 1e-3 * rng.normal(size=chain.dof), w, p)[1]


@pytest.mark.parametrize("kind", ["asmc", "admittance"])
def test_the_columns_are_the_getters_bit_for_bit(kind):
    chain = arms.load("sawyer").chain()
    ctl = (
        asmc.Asmc(chain, asmc.AsmcConfig.sawyer())
        if kind == "asmc"
        else asmc.Admittance(chain, asmc.AdmittanceConfig.paper())
    )
    table, kept = asmc.DiagnosticsTable(40), []
    for d in ticks(ctl, chain, 30):
        table.push(d)
        kept.append({f: np.array(getattr(d, f)) for f in FIELDS} | {"active": d.active, "phase": d.phase})
    cols = table.columns()
    assert len(table) == 30 and set(cols) == {*FIELDS, "active", "contact"}
    for f in FIELDS:
        assert cols[f].dtype == np.float64 and cols[f].shape == (30, kept[0][f].size)
        assert np.array_equal(cols[f], np.stack([k[f] for k in kept])), f  # bit for bit
    assert cols["active"].dtype == bool and cols["active"].tolist() == [k["active"] for k in kept]
    assert cols["contact"].tolist() == [k["phase"] == "contact" for k in kept]
    if kind == "asmc":  # its approach, then contact (the CAC's paper config starts in contact)
        assert not cols["contact"].all() and cols["contact"].any()


def test_a_full_table_and_a_bad_capacity_are_refused():
    chain = arms.load("sawyer").chain()
    ctl = asmc.Asmc(chain, asmc.AsmcConfig.sawyer())
    table = asmc.DiagnosticsTable(2)
    for d in ticks(ctl, chain, 2):
        table.push(d)
    (d,) = ticks(ctl, chain, 1)
    with pytest.raises(IndexError, match="full"):
        table.push(d)
    assert len(table) == 2 and table.columns()["wrench"].shape == (2, 6)
    with pytest.raises(ValueError, match="capacity"):
        asmc.DiagnosticsTable(0)
    with pytest.raises(OverflowError):
        asmc.DiagnosticsTable(-1)
    with pytest.raises(TypeError):
        table.push("not diagnostics")


def test_an_empty_table_gives_empty_columns():
    cols = asmc.DiagnosticsTable(5).columns()
    assert cols["wrench"].shape == (0, 6) and cols["contact"].shape == (0,)


def test_the_docstrings_example_runs():
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    (test,) = [t for t in doctest.DocTestFinder().find(asmc.DiagnosticsTable, globs={}) if t.examples]
    assert runner.run(test).failed == 0 and runner.run(test).attempted >= 10
