"""The Python API reference: every public class, method and property of
`asmc` has a docstring that Python shows (`help()`, IDEs), written for
Python readers (no Rust intra-doc link syntax), and the HTML reference
(`scripts/docs`, pdoc) builds with every local link resolving."""

from __future__ import annotations

import inspect
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

import asmc

ROOT = Path(__file__).resolve().parents[1]
#: Rust doc syntax that reads as noise in Python: [`X`](crate::X), crate:: paths.
RUST_LINKS = re.compile(r"\]\((crate|super|self)::|\bcrate::")


def public():
    for name in asmc.__all__:
        obj = getattr(asmc, name)
        yield name, obj
        if inspect.isclass(obj):
            for attr, value in vars(obj).items():
                if not attr.startswith("_"):
                    yield f"{name}.{attr}", value


def test_every_public_item_has_a_python_docstring():
    undocumented = [n for n, o in public() if not (getattr(o, "__doc__", None) or "").strip()]
    assert undocumented == []
    rust = [n for n, o in public() if RUST_LINKS.search(o.__doc__ or "")]
    assert rust == [], f"Rust link syntax in {rust}"


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.hrefs: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.hrefs += [v for k, v in attrs if k == "href" and v]


def test_the_html_reference_builds_and_its_links_resolve(tmp_path):
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "docs"), str(tmp_path), "--no-table"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    pages = sorted(tmp_path.rglob("*.html"))
    names = {p.relative_to(tmp_path).as_posix() for p in pages}
    assert {"asmc.html", "asmc/sim.html", "asmc/sim/render.html"} <= names, names
    broken = []
    for page in pages:
        parser = _Links()
        parser.feed(page.read_text())
        for href in parser.hrefs:
            target = href.split("#", 1)[0]
            if not target or "://" in target or target.startswith("mailto:"):
                continue
            if not (page.parent / target).resolve().is_file():
                broken.append(f"{page.name} → {href}")
    assert broken == []
    assert "AsmcConfig" in (tmp_path / "asmc.html").read_text()


@pytest.mark.parametrize(
    ("kind", "config"), [("asmc", asmc.AsmcConfig.sawyer()), ("admittance", asmc.AdmittanceConfig.paper())]
)
def test_every_config_key_is_described_and_the_table_is_current(kind, config):
    """A key added to a config without a description fails here; so does a
    description of a key that no longer exists, or a stale docs table."""
    from asmc.config_keys import ADMITTANCE, ASMC, keys_of, markdown, table

    described = ASMC if kind == "asmc" else ADMITTANCE
    assert sorted(keys_of(config)) == sorted(described)
    rows = table(kind)
    assert all(r["unit"] and r["meaning"] for r in rows)
    if kind == "asmc":
        row = next(r for r in rows if r["key"] == "reaching_floor")
        assert (row["sawyer"], row["paper"]) == (1.5, None)
    assert (ROOT / "docs" / "config-keys.md").read_text() == markdown(), (
        "run scripts/docs to refresh docs/config-keys.md"
    )
