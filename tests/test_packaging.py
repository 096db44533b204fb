"""Packaging: every third-party import is a declared dependency, and the version comes from git.

The import scan reads the code with ast (nothing is imported): every `import x` / `from x import y`
in src/perchpipe/**/*.py and workflow/scripts/*.py, anywhere in the file (a lazy import inside a
function needs its distribution installed just as much), is mapped to the distributions that
provide the top-level name x (importlib.metadata.packages_distributions()), and one of them must be
in pyproject.toml's [project] dependencies. A package that only arrives through another one
(casadi through aerosandbox) is not enough: the other may drop it.
"""

from __future__ import annotations

import ast
import importlib.metadata
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import perchpipe

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
FIRST_PARTY = {"perchpipe"}


def _normalize(name: str) -> str:
    """A distribution name in PEP 503 normal form (PyYAML -> pyyaml, typing_extensions -> typing-extensions)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def _declared(requirements: list[str]) -> set[str]:
    names = set()
    for req in requirements:
        match = re.match(r"\s*([A-Za-z0-9][A-Za-z0-9._-]*)", req)
        assert match, f"pyproject.toml: cannot read a distribution name from {req!r}"
        names.add(_normalize(match[1]))
    return names


def _scanned_files() -> list[Path]:
    return sorted((ROOT / "src" / "perchpipe").rglob("*.py")) + sorted((ROOT / "workflow" / "scripts").glob("*.py"))


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, top-level module name) of every absolute import in the file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name.partition(".")[0]) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module.partition(".")[0]))
    return sorted(found)


def undeclared_imports(files: list[Path], declared: set[str], distributions: dict[str, list[str]]) -> list[str]:
    """One line per third-party import whose distribution is not declared: 'file:line: import x ...'."""
    problems = []
    for path in files:
        for line, name in _imports(path):
            if name in sys.stdlib_module_names or name in FIRST_PARTY:
                continue
            if (path.parent / f"{name}.py").is_file() or (path.parent / name / "__init__.py").is_file():
                continue  # a module beside the file (a workflow script's helper)
            where = f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}:{line}"
            dists = distributions.get(name, [])
            if not dists:
                problems.append(f"{where}: import {name}: no installed distribution provides it")
            elif not declared & {_normalize(d) for d in dists}:
                problems.append(
                    f"{where}: import {name}: distribution {' or '.join(sorted(set(dists)))} "
                    "is not declared in pyproject.toml [project] dependencies"
                )
    return problems


def test_every_third_party_import_is_a_declared_dependency():
    files = _scanned_files()
    assert len(files) > 10, f"found only {len(files)} files to scan under src/perchpipe and workflow/scripts"
    declared = _declared(PYPROJECT["project"]["dependencies"])
    problems = undeclared_imports(files, declared, importlib.metadata.packages_distributions())
    assert not problems, "undeclared third-party imports:\n" + "\n".join(problems)


def test_the_import_scan_names_the_file_and_the_import(tmp_path):
    """The scan itself: a transitive-only package and an unknown one are reported; the rest are not."""
    module = tmp_path / "mod.py"
    module.write_text(
        "import os\nimport yaml\nfrom perchpipe import io\nimport helper\n"
        "def f():\n    import casadi as ca\n    from no_such_package_xyz.sub import g\n",
        encoding="utf-8",
    )
    (tmp_path / "helper.py").write_text("", encoding="utf-8")
    distributions = {"yaml": ["PyYAML"], "casadi": ["casadi"]}
    problems = undeclared_imports([module], {"pyyaml"}, distributions)
    assert problems == [
        f"{module}:6: import casadi: distribution casadi is not declared in pyproject.toml [project] dependencies",
        f"{module}:7: import no_such_package_xyz: no installed distribution provides it",
    ]


def test_optional_dependency_groups():
    extras = PYPROJECT["project"]["optional-dependencies"]
    assert _declared(extras["test"]) == {"pytest"}
    assert {"ruff", "snakefmt"} <= _declared(extras["lint"])


def test_version_is_the_installed_metadata():
    assert perchpipe.__version__ == importlib.metadata.version("perchpipe")


def test_version_comes_from_git_without_a_time_of_day():
    assert PYPROJECT["project"].get("dynamic") == ["version"] and "version" not in PYPROJECT["project"]
    assert any(req.startswith("setuptools-scm") for req in PYPROJECT["build-system"]["requires"])
    scm = PYPROJECT["tool"]["setuptools_scm"]
    assert scm["fallback_version"] == perchpipe._FALLBACK_VERSION
    # a dirty tree's version is recorded in every artifact: a timestamp would make two runs on the
    # same inputs differ; node-and-date marks it with the day only (.dYYYYMMDD)
    assert scm.get("local_scheme", "node-and-date") in {"node-and-date", "no-local-version", "dirty-tag"}
    assert not re.search(r"\.d\d{9,}", perchpipe.__version__), perchpipe.__version__


def test_import_perchpipe_loads_none_of_the_scientific_stack():
    """`import perchpipe` runs at Snakemake parse time: it must stay light."""
    heavy = ["numpy", "scipy", "pandas", "pyarrow", "matplotlib", "casadi", "aerosandbox", "neuralfoil", "yaml"]
    code = f"import sys, perchpipe; print(' '.join(m for m in {heavy!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "", f"import perchpipe loaded {out}"
