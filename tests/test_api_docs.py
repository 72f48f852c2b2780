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


def test_the_stubs_carry_the_docstrings_for_ides():
    """IDEs read `_core.pyi`, not the extension: its docstrings are the
    extension's (scripts/stubs copies them)."""
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "stubs"), "--check"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr


#: A shape as the docstrings write it: (6,), (n,), (6, n), (3, 3), (k, 6).
SHAPE = re.compile(r"\((\d+|n|m|k)(, ?(\d+|n|m))?,?\)")
#: Units and the like a docstring of a number or an array names.
UNITS = re.compile(
    r"\b(m|rad|s|N|N·m|Hz|kg|m/s|rad/s|rad/s²|m/s²|dimensionless|booleans?|strings?)\b|(?i:rotation)|ranks?|units of"
)


def test_every_array_the_api_returns_states_its_shape_and_unit():
    """help() on any property or method that gives an array says its shape
    (n: the chain's joint count) and its unit (or that it is a rotation,
    flags, a rank)."""
    import ast

    stubs = ast.parse((ROOT / "python" / "asmc" / "_core.pyi").read_text())
    missing = []
    for cls in (n for n in stubs.body if isinstance(n, ast.ClassDef)):
        for fn in (n for n in cls.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")):
            returns = ast.unparse(fn.returns) if fn.returns else ""
            if "_Array" not in returns:
                continue
            doc = getattr(getattr(asmc, cls.name), fn.name).__doc__ or ""
            if not SHAPE.search(doc) or not UNITS.search(doc):
                missing.append(f"{cls.name}.{fn.name}")
    assert missing == []


@pytest.mark.parametrize("kind", ["asmc", "admittance"])
def test_help_on_a_config_lists_every_key_with_its_unit_and_defaults(kind):
    from asmc.config_keys import keys_of, table

    cls = asmc.AsmcConfig if kind == "asmc" else asmc.AdmittanceConfig
    doc = cls.__doc__ or ""
    keys = keys_of(cls.paper())
    assert keys and all(f"``{k}``" in doc for k in keys)
    flat = " ".join(doc.split())  # the entries are wrapped
    for row in table(kind):
        assert " ".join(f"``{row['key']}`` ({row['unit']}): {row['meaning']}. Default: ".split()) in flat
