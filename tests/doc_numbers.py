"""Numbers the docs state, read from the docs themselves, so a test
compares a run with what the page says rather than with a copy of it."""

from __future__ import annotations

import re
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"


def table(page: str, after: str) -> list[list[str]]:
    """The cells of the first Markdown table after the line that starts
    with `after` on `docs/<page>`, header and separator left out."""
    lines = (DOCS / page).read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(after))
    rows, inside = [], False
    for line in lines[start + 1 :]:
        if line.startswith("|"):
            inside = True
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
        elif inside:
            break
    return rows[2:]


def number(cell: str) -> float:
    """The first number in a cell (a minus sign as − or -)."""
    m = re.search(r"[−-]?\d+(?:\.\d+)?", cell)
    assert m, f"no number in {cell!r}"
    return float(m.group(0).replace("−", "-"))
