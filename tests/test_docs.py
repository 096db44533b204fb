"""The documentation points at things that exist: code names, tests and files.

docs/methods cites the function behind each equation, docs/validation.md the test behind each
claim; both go stale silently when code moves. These tests resolve every citation.
"""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted([ROOT / "README.md", *ROOT.glob("docs/**/*.md")])
DOTTED = re.compile(r"`(perchpipe(?:\.[A-Za-z_][A-Za-z0-9_]*)+)`")
TEST_CITATION = re.compile(r"(tests/[\w/]+\.py)(?:::(\w+))?")
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def _resolve(dotted: str) -> bool:
    """True if ``dotted`` is a module, or an attribute chain reachable from one."""
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            if not hasattr(obj, name):
                return False
            obj = getattr(obj, name)
        return True
    return False


def _test_names(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.ClassDef)}


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_cited_code_names_exist(doc: Path) -> None:
    text = doc.read_text(encoding="utf-8")
    missing = sorted({name for name in DOTTED.findall(text) if not _resolve(name)})
    assert not missing, f"{doc.relative_to(ROOT)} cites names that do not exist: {missing}"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_cited_tests_exist(doc: Path) -> None:
    missing = []
    for file, name in TEST_CITATION.findall(doc.read_text(encoding="utf-8")):
        path = ROOT / file
        if not path.is_file() or (name and name not in _test_names(path)):
            missing.append(f"{file}::{name}" if name else file)
    assert not missing, f"{doc.relative_to(ROOT)} cites tests that do not exist: {sorted(set(missing))}"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(doc: Path) -> None:
    broken = [
        target
        for target in LINK.findall(doc.read_text(encoding="utf-8"))
        if "://" not in target and not target.startswith("mailto:") and not (doc.parent / target).exists()
    ]
    assert not broken, f"{doc.relative_to(ROOT)} links to missing files: {broken}"


def test_readme_is_a_front_door() -> None:
    """At most about 200 lines, and no hand-typed study tables (numbers live in the generated report)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 210
    assert "results/reproduction.md" in text
    assert "make reproduce" in text and "make test" in text
