"""§7.4 toward the CAC's stability edge (docs/cac-edge.md, scripts/cac-edge):
cells of the page's tables run again and compared with what the page says,
and the one cell the page calls a flip between 4 and 5 % by the path."""

from __future__ import annotations

import importlib.util
from importlib.machinery import SourceFileLoader
from pathlib import Path

import pytest

from asmc.sim import measures

import doc_numbers

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "cac-edge"


def _script():
    loader = SourceFileLoader("cac_edge", str(SCRIPT))
    spec = importlib.util.spec_from_loader("cac_edge", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


cac_edge = _script()
LESS_DAMPED = cac_edge.SCENES[1]


def _cell(label: str, g: str, column: int) -> list[float]:
    """(Fz RMS N, tracking mm, path oscillation mm) of a table's cell."""
    row = next(r for r in doc_numbers.table("cac-edge.md", f"**{label}**") if r[0] == g)
    return [doc_numbers.number(part) for part in row[column].split(",")[0].split("/")]


@pytest.fixture(scope="module")
def past_the_edge():
    """The less damped scene's CAC at g = 3, je = 0, 4 and 5 %."""
    _, k, c = LESS_DAMPED
    return {
        je: cac_edge.metrics("jacobian-error-cac-0", cac_edge.scene(k, c, je) | cac_edge.cac(3.0))
        for je in (0.0, 0.04, 0.05)
    }


@pytest.mark.parametrize("column", [1, 2, 3], ids=["0 %", "4 %", "5 %"])
def test_the_less_damped_cac_at_g_3_gives_the_pages_numbers(past_the_edge, column):
    m = past_the_edge[cac_edge.ERRORS[column - 1]]
    measured = [m["fz_error_rms"], 1e3 * m["tracking_rms"], 1e3 * m["path_oscillation"]]
    assert measured == pytest.approx(_cell(LESS_DAMPED[0], "3", column), rel=0.03, abs=0.006)


def test_past_its_edge_the_cac_flips_between_4_and_5_percent_by_the_path_only(past_the_edge):
    """The page's one flip: stable at 4 %, unstable at 5 % by
    `measures.stable` — through the path, while the force already fails at
    je = 0 (≫ the paper's gains' 1.5 N), so the page does not count it."""
    ref, four, five = (past_the_edge[je] for je in (0.0, 0.04, 0.05))
    assert measures.stable(four, ref) and not measures.stable(five, ref)
    assert measures.stable_path(four) and not measures.stable_path(five)
    assert five["fz_error_rms"] <= 2.0 * ref["fz_error_rms"]  # not by the force
    assert ref["fz_error_rms"] > 10.0  # already oscillating without error


def test_at_the_papers_gains_the_path_does_not_oscillate_under_any_reading_of_s():
    """At g = 1 in the shipped scene, the CAC at 5 % with S's rows 4–6 as
    the print reads them (draws 1 and 2) keeps its path still (0.01 mm,
    the page's S table) and the force held."""
    _, k, c = cac_edge.SCENES[0]
    for draw in (1, 2):
        m = cac_edge.metrics("jacobian-error-cac-0", cac_edge.scene(k, c, 0.05) | {"config.jacobian_error_signs": draw})
        assert m["stop"] is None and m["fz_error_rms"] < 1.3, (draw, m["fz_error_rms"])
        assert m["path_oscillation"] < 0.05e-3, (draw, m["path_oscillation"])
