"""Rerun triggers from the code: each rule's ``params.code`` covers exactly what its script imports.

Checked against two sources independent of :mod:`perchpipe.tools.codehash`'s own parser: the
standard library's :mod:`modulefinder` (which reads the bytecode, lazy imports included), and
``sys.modules`` after really running each adapter script's imports in a subprocess. And: editing
a module a script imports only transitively changes the rule's hash; ``touch`` does not.
"""

from __future__ import annotations

import json
import modulefinder
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from perchpipe.tools import codehash
from perchpipe.tools.configdoc.workflow import load_workflow

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"
SCRIPTS = REPO / "workflow" / "scripts"


@pytest.fixture(scope="module")
def rule_scripts() -> dict[str, tuple[Path, str]]:
    """{rule: (its adapter script, its params.code)} of every rule with a script, from Snakemake."""
    wf = load_workflow(REPO)
    out = {name: (rule.script, rule.params["code"]) for name, rule in wf.rules.items() if rule.script is not None}
    assert len(out) >= 16
    return out


def test_every_rules_code_hash_is_its_own_scripts(rule_scripts: dict[str, tuple[Path, str]]) -> None:
    """The hash a rule's jobs record is derived from the script the rule runs (not another's)."""
    for rule, (script, code) in rule_scripts.items():
        assert code == codehash.script_code_hash(script), rule


class _PerchpipeFinder(modulefinder.ModuleFinder):
    """modulefinder following perchpipe's modules only (third-party imports are not scanned)."""

    def import_hook(self, name, caller=None, fromlist=None, level=-1):  # noqa: ANN001, ANN201
        if level == 0 and name.split(".")[0] != codehash.PACKAGE:
            return None
        return super().import_hook(name, caller, fromlist, level)


def _modulefinder_set(script: Path) -> set[str]:
    finder = _PerchpipeFinder(path=[str(SRC), *sys.path])
    finder.run_script(str(script))
    return {name for name in finder.modules if name.split(".")[0] == codehash.PACKAGE}


def test_derived_modules_are_modulefinders(rule_scripts: dict[str, tuple[Path, str]]) -> None:
    """For every rule, the modules its hash covers are those modulefinder finds in its script
    (a missed import, e.g. a new submodule of a package the script imports, fails here)."""
    for rule, (script, _) in rule_scripts.items():
        assert set(codehash.module_closure(script)) == _modulefinder_set(script), rule


_RUN_IMPORTS = textwrap.dedent("""\
    import json, runpy, sys
    class _Stop(Exception):
        pass
    class _Snakemake:
        def __getattr__(self, name):
            raise _Stop(name)
    out = {}
    for script in sys.argv[1:]:
        for name in [m for m in sys.modules if m.split(".")[0] == "perchpipe"]:
            del sys.modules[name]
        try:
            runpy.run_path(script, init_globals={"snakemake": _Snakemake()})
        except _Stop:
            pass
        except ImportError as exc:
            out[script] = {"error": str(exc)}
            continue
        out[script] = sorted(m for m in sys.modules if m.split(".")[0] == "perchpipe")
    print(json.dumps(out))
""")


def test_modules_a_script_really_imports_are_hashed(rule_scripts: dict[str, tuple[Path, str]]) -> None:
    """Run each adapter script's imports (up to its first use of ``snakemake``) in a subprocess:
    every perchpipe module then in ``sys.modules`` is in the rule's hash, and the module-level
    imports the parser finds are exactly those (so its resolution of packages, from-imports and
    relative imports is Python's)."""
    scripts = sorted({str(script) for script, _ in rule_scripts.values()})
    env = {**os.environ, "PYTHONPATH": str(SRC), "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-c", _RUN_IMPORTS, *scripts], capture_output=True, text=True, env=env, timeout=600
    )
    assert proc.returncode == 0, proc.stderr
    loaded = json.loads(proc.stdout.splitlines()[-1])
    broken = {script: found["error"] for script, found in loaded.items() if isinstance(found, dict)}
    for script in set(scripts) - set(broken):
        really = set(loaded[script])
        assert really <= set(codehash.module_closure(script)), (script, really - set(codehash.module_closure(script)))
        assert really == set(codehash.module_closure(script, eager_only=True)), script
    assert not broken, broken


# ---------------------------------------------------------------------------- a scratch package


@pytest.fixture()
def scratch(tmp_path: Path) -> Path:
    """A small package ``perchpipe`` with every kind of import the resolver handles; returns its dir."""
    files = {
        "__init__.py": "",
        "a/__init__.py": "from . import helpers\n",
        "a/helpers.py": "from ..b.deep import VALUE\n",
        "a/unused.py": "X = 1\n",
        "b/__init__.py": "",
        "b/deep.py": "VALUE = 1\n",
        "b/names.py": "def f():\n    from perchpipe.c import lazy\n    return lazy\n",
        "c/__init__.py": "",
        "c/lazy.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import perchpipe.c.typing_only\n",
        "c/typing_only.py": "",
        "stage.py": "import perchpipe.a\nfrom perchpipe.b.names import f\n",
    }
    pkg = tmp_path / "perchpipe"
    for rel, text in files.items():
        (pkg / rel).parent.mkdir(parents=True, exist_ok=True)
        (pkg / rel).write_text(text)
    (tmp_path / "adapter.py").write_text("from perchpipe.stage import f\nimport numpy\n")
    return pkg


def test_resolution_of_every_import_kind(scratch: Path) -> None:
    script = scratch.parent / "adapter.py"
    full = codehash.module_closure(script, scratch)
    assert set(full) == {
        "perchpipe",
        "perchpipe.stage",
        "perchpipe.a",  # import perchpipe.a (a package: its __init__ runs)
        "perchpipe.a.helpers",  # from . import helpers (a submodule, relative)
        "perchpipe.b",
        "perchpipe.b.deep",  # from ..b.deep import VALUE (a name of a module, two levels up)
        "perchpipe.b.names",  # from perchpipe.b.names import f
        "perchpipe.c",
        "perchpipe.c.lazy",  # inside a function: runs when the job calls it
        "perchpipe.c.typing_only",  # under TYPE_CHECKING: hashed too (harmless)
    }
    assert full["perchpipe.a"] == scratch / "a" / "__init__.py"
    eager = codehash.module_closure(script, scratch, eager_only=True)
    assert set(full) - set(eager) == {"perchpipe.c", "perchpipe.c.lazy", "perchpipe.c.typing_only"}
    # modulefinder agrees on the scratch package too
    finder = _PerchpipeFinder(path=[str(scratch.parent)])
    finder.run_script(str(script))
    assert {n for n in finder.modules if n.startswith("perchpipe")} == set(full)


def test_a_transitive_edit_changes_the_hash_and_touch_does_not(scratch: Path) -> None:
    script = scratch.parent / "adapter.py"
    before = codehash.script_code_hash(script, scratch)
    assert len(before) == 16 and int(before, 16) >= 0
    deep = scratch / "b" / "deep.py"  # reached only through a.helpers' relative import
    st = deep.stat()
    os.utime(deep, (st.st_atime + 1000, st.st_mtime + 1000))
    assert codehash.script_code_hash(script, scratch) == before
    (scratch / "a" / "unused.py").write_text("X = 2\n")  # imported by nothing
    assert codehash.script_code_hash(script, scratch) == before
    deep.write_text("VALUE = 2\n")
    after = codehash.script_code_hash(script, scratch)
    assert after != before
    deep.write_text("VALUE = 1\n")
    assert codehash.script_code_hash(script, scratch) == before
    script.write_text(script.read_text() + "# a comment is an edit\n")
    assert codehash.script_code_hash(script, scratch) != before


def test_a_real_rules_hash_follows_a_transitive_edit(tmp_path: Path) -> None:
    """On a copy of the real package: an edit of a module the trajectory script reaches only
    through other modules changes its hash, and leaves the wing study's alone."""
    pkg = tmp_path / "perchpipe"
    shutil.copytree(SRC / "perchpipe", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    trajectory, wing = SCRIPTS / "trajectory.py", SCRIPTS / "wing_study.py"
    closure = codehash.module_closure(trajectory, pkg)
    direct = {imp.name for imp in codehash.direct_imports(trajectory, package_dir=pkg)}
    deep = sorted(set(closure) - direct - set(codehash.module_closure(wing, pkg)))
    assert deep, "the trajectory script imports nothing beyond its direct imports"
    before = codehash.script_code_hash(trajectory, pkg), codehash.script_code_hash(wing, pkg)
    target = closure[deep[0]]
    target.write_text(target.read_text() + "\n# edited\n")
    after = codehash.script_code_hash(trajectory, pkg), codehash.script_code_hash(wing, pkg)
    assert after[0] != before[0] and after[1] == before[1]


def test_hash_files_counts_names_and_bytes(tmp_path: Path) -> None:
    one, two = tmp_path / "one.py", tmp_path / "two.py"
    one.write_text("X = 1\nY = 2\n")
    two.write_text("")
    h = codehash.hash_files({"a": one, "b": two})
    assert codehash.hash_files({"b": two, "a": one}) == h  # order of the mapping does not matter
    assert codehash.hash_files({"a": two, "b": one}) != h  # the same bytes under other names
    with pytest.raises(FileNotFoundError):
        codehash.script_code_hash(tmp_path / "missing.py")
