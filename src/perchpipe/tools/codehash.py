"""Code hashes of workflow rules, derived from what their adapter scripts import.

A rule's ``params.code`` is a content hash of its adapter script (``workflow/scripts/<rule>.py``)
and of every perchpipe module the script imports, transitively: a real edit of any of them reruns
the rule, and a ``touch`` (or a checkout that leaves the bytes alone) reruns nothing.

The imports are found by parsing the sources with :mod:`ast`, never by importing them: the
Snakefile calls this module at parse time, where neither the time nor the packages (numpy, casadi,
...) to import the stages can be assumed. Only the standard library is used here.

Resolved, inside the ``perchpipe`` package: ``import perchpipe.a.b`` (the packages ``perchpipe``
and ``perchpipe.a`` too, whose ``__init__`` files run), ``from perchpipe.a import b`` (``b`` a
submodule or a name), relative imports, and imports inside functions (a lazy import runs in the job
as well). Imports of other packages are ignored: their versions are the lock file's business.
Not seen: a module imported by name at run time (``importlib.import_module``); perchpipe has none,
and ``tests/test_codehash.py`` compares the result with what each script really imports.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "PACKAGE",
    "ModuleImport",
    "direct_imports",
    "hash_files",
    "module_closure",
    "module_file",
    "script_code_hash",
]

#: The package whose modules count; imports of anything else are ignored.
PACKAGE = "perchpipe"

PathLike = str | os.PathLike[str]


def _package_dir(package_dir: PathLike | None) -> Path:
    """``src/perchpipe`` (the package beside this module) unless another one is given (tests)."""
    return Path(__file__).resolve().parents[1] if package_dir is None else Path(package_dir)


def module_file(name: str, package_dir: PathLike | None = None) -> Path | None:
    """The source file of module ``name`` (``"perchpipe.aero.polars"``; a package's ``__init__.py``),
    or ``None`` if the package has no such module."""
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return None
    base = _package_dir(package_dir).joinpath(*parts[1:])
    for candidate in (base / "__init__.py", base.with_suffix(".py")) if len(parts) > 1 else (base / "__init__.py",):
        if candidate.is_file():
            return candidate
    return None


@dataclass(frozen=True)
class ModuleImport:
    """One perchpipe module a source file imports; ``eager`` when the import runs as the file is
    imported (module level), not only when a function is called (or under ``TYPE_CHECKING``)."""

    name: str
    eager: bool


def _with_parents(name: str) -> Iterator[str]:
    """``a.b.c`` -> ``a``, ``a.b``, ``a.b.c``: importing a module runs its packages' ``__init__`` first."""
    parts = name.split(".")
    for i in range(1, len(parts) + 1):
        yield ".".join(parts[:i])


def _resolve_from(node: ast.ImportFrom, module: str, is_package: bool) -> str | None:
    """The absolute module a ``from ... import`` statement in ``module`` names (``None``: outside)."""
    if node.level == 0:
        return node.module
    package = module.split(".") if is_package else module.split(".")[:-1]
    if node.level - 1 > len(package) - 1:
        return None  # beyond the top-level package
    base = package[: len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _import_nodes(tree: ast.AST, eager: bool = True) -> Iterator[tuple[ast.Import | ast.ImportFrom, bool]]:
    """Every import statement of ``tree`` with whether it runs at import time (module level)."""
    for child in ast.iter_child_nodes(tree):
        if isinstance(child, (ast.Import, ast.ImportFrom)):
            yield child, eager
        elif isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            yield from _import_nodes(child, eager=False)
        elif isinstance(child, ast.If) and _is_type_checking(child.test):
            for stmt in child.body:
                yield from _import_nodes(ast.Module(body=[stmt], type_ignores=[]), eager=False)
            for stmt in child.orelse:
                yield from _import_nodes(ast.Module(body=[stmt], type_ignores=[]), eager=eager)
        else:
            yield from _import_nodes(child, eager)


def direct_imports(
    source: PathLike, module: str = "__main__", package_dir: PathLike | None = None
) -> list[ModuleImport]:
    """The perchpipe modules the file ``source`` (module ``module``) imports itself, packages included."""
    path = Path(source)
    stat = path.stat()
    return list(_direct_imports(path, stat.st_mtime_ns, stat.st_size, module, package_dir))


@functools.lru_cache(maxsize=1024)
def _direct_imports(
    path: Path, _mtime_ns: int, _size: int, module: str, package_dir: PathLike | None
) -> tuple[ModuleImport, ...]:
    """:func:`direct_imports`, parsed once per version of a file (the rules share most modules)."""
    tree = ast.parse(path.read_bytes(), filename=str(path))
    is_package = path.name == "__init__.py"
    found: dict[str, bool] = {}

    def add(name: str | None, eager: bool) -> None:
        if name is None or name.split(".")[0] != PACKAGE:
            return
        for parent in _with_parents(name):
            if module_file(parent, package_dir) is not None:
                found[parent] = found.get(parent, False) or eager

    for node, eager in _import_nodes(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name, eager)
            continue
        target = _resolve_from(node, module, is_package)
        add(target, eager)
        if target is not None:
            for alias in node.names:  # a name, or a submodule (then imported too)
                if alias.name != "*" and module_file(f"{target}.{alias.name}", package_dir) is not None:
                    add(f"{target}.{alias.name}", eager)
    return tuple(ModuleImport(name, eager) for name, eager in sorted(found.items()))


def module_closure(
    script: PathLike, package_dir: PathLike | None = None, *, eager_only: bool = False
) -> dict[str, Path]:
    """Every perchpipe module ``script`` imports, transitively: ``{module name: source file}``.

    With ``eager_only``, only the imports that run when the script is started (module-level
    imports, followed through module-level imports), i.e. what ``sys.modules`` holds after the
    script's imports ran; by default lazy imports (inside functions) are followed too, since a job
    runs them.
    """
    out: dict[str, Path] = {}
    todo: list[tuple[Path, str]] = [(Path(script), "__main__")]
    while todo:
        path, name = todo.pop()
        for imp in direct_imports(path, name, package_dir):
            if imp.name in out or (eager_only and not imp.eager):
                continue
            file = module_file(imp.name, package_dir)
            assert file is not None  # direct_imports keeps existing modules only
            out[imp.name] = file
            todo.append((file, imp.name))
    return dict(sorted(out.items()))


def hash_files(entries: Mapping[str, PathLike]) -> str:
    """First 16 hex digits of a sha256 over ``{key: file}``: each key (sorted), length and bytes.

    Only names and contents count, so ``touch`` leaves the hash alone and a real edit changes it.
    """
    digest = hashlib.sha256()
    for key in sorted(entries):
        content = Path(entries[key]).read_bytes()
        digest.update(key.encode("utf-8") + b"\0")
        digest.update(str(len(content)).encode("ascii") + b"\0")
        digest.update(content)
    return digest.hexdigest()[:16]


def _extra_entries(extra_files: Iterable[PathLike]) -> dict[str, Path]:
    entries = {}
    for extra in extra_files:
        file = Path(extra)
        if not file.is_file():
            raise FileNotFoundError(f"code_hash: no such file {file}")
        entries[f"extra/{file.name}"] = file
    return entries


def script_code_hash(script: PathLike, package_dir: PathLike | None = None) -> str:
    """Code hash of a rule's adapter ``script``: the script (by base name) and every perchpipe
    module it imports, transitively (:func:`module_closure`), each keyed by its path in the package."""
    package = _package_dir(package_dir)
    entries: dict[str, Path] = _extra_entries([script])
    for file in module_closure(script, package).values():
        entries[f"{PACKAGE}/{file.relative_to(package).as_posix()}"] = file
    return hash_files(entries)
