"""Checks of the config before any job runs: strict types, the files it names, known airfoils.

Snakemake's ``validate()`` fills in the schema's defaults and stops at the first error, and its
``integer`` accepts ``4.0`` (JSON Schema counts a float with no fraction as an integer). The
workflow therefore runs :func:`check_config` right after it, which

* validates the whole config again with a strict type checker (``integer`` means a YAML integer,
  never ``4.0``; a boolean is never a number) and reports *every* error, each with its key;
* checks every file the config names, found through the schema annotation
  ``x-perchpipe-file`` (see :data:`FILE_KEYWORD`), so that a key added later that names a file
  is checked by giving it the annotation, with no code change. A named file that is missing would
  otherwise be ignored by Snakemake whenever the output it feeds already exists.

Relative paths are resolved against the working directory (the workflow's directory), as
Snakemake resolves rule inputs.
"""

from __future__ import annotations

import functools
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from importlib.util import find_spec
from pathlib import Path
from typing import Any

__all__ = [
    "FILE_KEYWORD",
    "ConfigError",
    "NamedFile",
    "check_config",
    "check_config_files",
    "check_named_files",
    "known_airfoil_name",
    "named_files",
    "strict_validator",
    "validate_strict",
]

#: Schema annotation of a key whose value names a file. Its value is the kind of file:
#: ``"file"``, any readable file; ``"airfoil"``, a NeuralFoil airfoil, i.e. a ``.dat`` path
#: (then a file) or a name from aerosandbox's UIUC database or a NACA 4-digit name.
FILE_KEYWORD = "x-perchpipe-file"

_NACA_4_DIGIT = re.compile(r"^\s*naca\s*\d{4}\s*$", re.IGNORECASE)


class ConfigError(ValueError):
    """A config that fails a check; the message lists every problem, each naming its key."""


@dataclass(frozen=True)
class NamedFile:
    """A config value that names a file: its dotted key, the value and the kind of file."""

    key: str
    value: str
    kind: str


def _dotted(path: Sequence[Any]) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


@functools.cache
def _strict_class() -> Any:
    from jsonschema import Draft202012Validator, validators

    checker = Draft202012Validator.TYPE_CHECKER.redefine_many(
        {
            "integer": lambda _, value: isinstance(value, int) and not isinstance(value, bool),
            "number": lambda _, value: isinstance(value, (int, float)) and not isinstance(value, bool),
        }
    )
    return validators.extend(Draft202012Validator, type_checker=checker)


def strict_validator(schema: Mapping[str, Any]) -> Any:
    """A draft 2020-12 validator of ``schema`` whose ``integer`` is a Python ``int`` (not ``4.0``,
    not ``True``) and whose ``number`` excludes booleans."""
    return _strict_class()(schema)


def validate_strict(cfg: Mapping[str, Any], schema: Mapping[str, Any], *, where: str = "config") -> None:
    """Validate ``cfg`` against ``schema`` with :func:`strict_validator`; raise
    :class:`ConfigError` listing every error as ``<where> <key>: <message>``."""
    errors = sorted(strict_validator(schema).iter_errors(cfg), key=lambda e: [str(p) for p in e.absolute_path])
    if errors:
        lines = [f"{where} {_dotted(list(e.absolute_path))}: {_short(e.message)}" for e in errors]
        raise ConfigError(f"{len(errors)} invalid value(s):\n  " + "\n  ".join(lines))


def _short(message: str, limit: int = 200) -> str:
    return message if len(message) <= limit else message[: limit - 3] + "..."


def named_files(cfg: Any, schema: Mapping[str, Any]) -> list[NamedFile]:
    """Every value of ``cfg`` that the schema annotates with :data:`FILE_KEYWORD`.

    The walk follows ``properties``, ``additionalProperties``, ``items`` and ``allOf``, and an
    ``if``/``then``/``else`` branch only where the ``if`` holds for the value (an airfoil's
    ``name`` is a file only when its ``source`` is ``neuralfoil``).
    """
    return list(_walk(schema, cfg, ()))


def _walk(schema: Any, value: Any, path: tuple[Any, ...]) -> Iterator[NamedFile]:
    if not isinstance(schema, Mapping):
        return
    kind = schema.get(FILE_KEYWORD)
    if kind is not None and isinstance(value, str):
        yield NamedFile(_dotted(path), value, str(kind))
    for sub in schema.get("allOf", ()):
        yield from _walk(sub, value, path)
    if "if" in schema:
        branch = "then" if strict_validator(schema["if"]).is_valid(value) else "else"
        yield from _walk(schema.get(branch), value, path)
    if isinstance(value, Mapping):
        properties = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        for key, item in value.items():
            sub = properties.get(key, extra if isinstance(extra, Mapping) else None)
            yield from _walk(sub, item, (*path, key))
    elif isinstance(value, list) and isinstance(schema.get("items"), Mapping):
        for index, item in enumerate(value):
            yield from _walk(schema["items"], item, (*path, index))


def _aerosandbox_airfoil_database() -> Path | None:
    """The UIUC airfoil directory that aerosandbox ships (found without importing aerosandbox)."""
    spec = find_spec("aerosandbox")
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(next(iter(spec.submodule_search_locations))) / "geometry" / "airfoil" / "airfoil_database"


def known_airfoil_name(name: str) -> bool:
    """Whether aerosandbox resolves ``name`` to coordinates: a NACA 4-digit name, or a file
    ``<name>`` or ``<name>.dat`` of its UIUC database (the lookup order of ``asb.Airfoil``)."""
    if _NACA_4_DIGIT.match(name):
        return True
    database = _aerosandbox_airfoil_database()
    if database is None or "/" in name or name in ("", ".", ".."):
        return False
    return (database / name).is_file() or (database / f"{name}.dat").is_file()


def _file_problem(path: Path) -> str | None:
    if not path.exists():
        return "no such file"
    if not path.is_file():
        return "not a regular file"
    if not os.access(path, os.R_OK):
        return "not readable"
    return None


def check_named_files(cfg: Mapping[str, Any], schema: Mapping[str, Any], *, base_dir: Path | str) -> None:
    """Check every file the config names (:func:`named_files`) against ``base_dir``; raise
    :class:`ConfigError` listing each problem with its key and path."""
    from perchpipe.aero.polar_names import is_coordinate_path

    base = Path(base_dir)
    problems = []
    # without aerosandbox (e.g. `snakemake --lint` where Snakemake alone is installed) its airfoil
    # database cannot be searched; no job that would use the name can run there either
    database = _aerosandbox_airfoil_database() is not None
    for named in named_files(cfg, schema):
        if named.kind == "airfoil" and not is_coordinate_path(named.value):
            if database and not known_airfoil_name(named.value):
                problems.append(
                    f"config {named.key}: {named.value!r} is neither a NACA 4-digit name nor an airfoil of the UIUC "
                    "database shipped with aerosandbox (a file name of aerosandbox/geometry/airfoil/airfoil_database "
                    "without .dat), and not a .dat path"
                )
            continue
        if named.kind not in ("file", "airfoil"):
            raise ValueError(f"schema: unknown {FILE_KEYWORD} kind {named.kind!r} at {named.key}")
        path = Path(named.value)
        problem = _file_problem(path if path.is_absolute() else base / path)
        if problem:
            problems.append(f"config {named.key}: {named.value}: {problem} (relative to {base})")
    if problems:
        raise ConfigError(f"{len(problems)} file(s) named in the config cannot be used:\n  " + "\n  ".join(problems))


def check_config_files(paths: Sequence[str | os.PathLike[str]]) -> None:
    """Read each existing config file strictly (:func:`perchpipe.tools.strict_yaml.load_yaml`): a syntax
    error or a duplicate key raises :class:`ConfigError` with ``<file>:<line>: <reason>`` for every
    file at fault. Snakemake's own loader names neither the file nor the line, and keeps the last
    of two equal keys."""
    from perchpipe.tools.strict_yaml import YAMLFileError, load_yaml

    problems = []
    for path in dict.fromkeys(str(p) for p in paths):
        if Path(path).is_file():
            try:
                load_yaml(path)
            except YAMLFileError as exc:
                problems.append(str(exc))
    if problems:
        raise ConfigError("config file(s) cannot be read:\n  " + "\n  ".join(problems))


def check_config(cfg: Mapping[str, Any], schema: Mapping[str, Any], *, base_dir: Path | str) -> None:
    """The strict schema (:func:`validate_strict`), then the named files (:func:`check_named_files`)."""
    validate_strict(cfg, schema)
    check_named_files(cfg, schema, base_dir=base_dir)
