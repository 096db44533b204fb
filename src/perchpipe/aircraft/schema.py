"""Validation of an aircraft file (``config/aircraft/*.yaml``) against its schema.

The schema, ``perchpipe/schemas/aircraft.schema.yaml`` (JSON Schema draft 2020-12, package
data), gives every key's type, unit-bearing description and range, the required keys, and
forbids unknown keys. :func:`validate` checks a mapping against it and, if that passes, runs the
cross-field checks the physics demands and a schema cannot express (:func:`cross_field_errors`).
It reports **every** problem at once, sorted by key, one line each::

    config/aircraft/my_plane.yaml: gravity_mps2: -9.8 is less than the minimum of 1
    config/aircraft/my_plane.yaml: mass.tail_mass_kg: 'heavy' is not of type 'number'
    config/aircraft/my_plane.yaml: wing: unknown key 'spann_m'; did you mean 'span_m'? (allowed: ...)

as one :class:`AircraftError` (a ``ValueError``; ``.errors`` holds the lines). Numbers are
strict: a boolean is not a number, ``.nan`` and ``.inf`` are rejected, and an ``integer`` key
would reject ``4.0``.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping, Sequence
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
from jsonschema import Draft202012Validator

from perchpipe.tools.strict_yaml import YAMLFileError, load_yaml, loads_yaml

__all__ = [
    "SCHEMA_RESOURCE",
    "AircraftError",
    "StrictValidator",
    "cross_field_errors",
    "dotted",
    "read_aircraft_file",
    "read_yaml_strictly",
    "schema",
    "schema_errors",
    "validate",
]

#: The schema inside the package (``importlib.resources.files("perchpipe") / SCHEMA_RESOURCE``).
SCHEMA_RESOURCE = "schemas/aircraft.schema.yaml"

#: Keys of ``nominal`` and ``limits`` that pair a nominal value with its range.
NOMINAL_KEYS = ("incidence_deg", "flaperon_deg", "boom_deg", "tail_incidence_deg", "elevator_deg")

Path_ = tuple[Any, ...]
Problem = tuple[Path_, str]


class AircraftError(ValueError):
    """An invalid aircraft definition. The message has one line per problem, each
    ``<file>: <dotted key>: <reason>``; ``errors`` is the tuple of those lines."""

    def __init__(self, message: str, errors: Sequence[str] | None = None) -> None:
        super().__init__(message)
        self.errors = tuple(errors) if errors is not None else (message,)


@cache
def schema() -> dict[str, Any]:
    """The aircraft schema (parsed once; do not modify the returned mapping)."""
    text = resources.files("perchpipe").joinpath(SCHEMA_RESOURCE).read_text(encoding="utf-8")
    return loads_yaml(text, name=f"perchpipe/{SCHEMA_RESOURCE}")


def _is_number(_checker: Any, value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _is_integer(_checker: Any, value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


#: Draft 2020-12 with strict numbers: finite, not bool; integers are ints (4.0 is not one).
StrictValidator = jsonschema.validators.extend(
    Draft202012Validator,
    type_checker=Draft202012Validator.TYPE_CHECKER.redefine_many({"number": _is_number, "integer": _is_integer}),
)


@cache
def _validator(section: str | None) -> Any:
    root = schema()
    node = root if section is None else {**root["properties"][section], "$defs": root.get("$defs", {})}
    return StrictValidator(node)


def dotted(path: Iterable[Any]) -> str:
    """``("limits", "elevator_deg", 1)`` -> ``limits.elevator_deg[1]``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _unknown(key: Any, allowed: Sequence[str]) -> str:
    close = difflib.get_close_matches(str(key), allowed, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"unknown key {key!r}{hint} (allowed: {', '.join(allowed)})"


def _problems_of(error: jsonschema.ValidationError) -> list[Problem]:
    """One or more (path, reason) of a jsonschema error, in the words of an aircraft file."""
    path, inst, kind = tuple(error.absolute_path), error.instance, error.validator
    if "propertyNames" in error.absolute_schema_path:
        if kind == "type":
            return [(path, f"key {inst!r} must be a string (write it in quotes)")]
        return [(path, f"key {inst!r}: {error.message}")]
    if kind == "required" and isinstance(inst, Mapping):
        return [(path + (k,), "missing required key") for k in error.validator_value if k not in inst]
    if kind == "additionalProperties" and isinstance(inst, Mapping):
        allowed = list(error.schema.get("properties", {}))
        return [(path, _unknown(k, allowed)) for k in inst if k not in allowed]
    if kind == "type" and isinstance(inst, float) and not math.isfinite(inst):
        return [(path, f"must be a finite number, got {inst}")]
    if kind in ("minItems", "maxItems") and isinstance(inst, list):
        lo, hi = error.schema.get("minItems"), error.schema.get("maxItems")
        want = f"exactly {lo}" if lo == hi else f"at least {lo}" if kind == "minItems" else f"at most {hi}"
        pair = " ([lo, hi])" if lo == hi == 2 else ""
        return [(path, f"{inst!r} has {len(inst)} item{'s' if len(inst) != 1 else ''}, needs {want}{pair}")]
    return [(path, error.message)]


def _sorted(problems: Iterable[Problem]) -> list[Problem]:
    return sorted(set(problems), key=lambda p: (tuple(str(x) for x in p[0]), p[1]))


def schema_errors(data: Any, section: str | None = None) -> list[Problem]:
    """Every schema violation of ``data`` (the whole file, or its ``section`` such as ``"wing"``),
    as sorted ``(key path, reason)`` pairs; paths of a section start with the section's name."""
    prefix = () if section is None else (section,)
    return _sorted((prefix + p, r) for e in _validator(section).iter_errors(data) for p, r in _problems_of(e))


def _wing_errors(w: Mapping[str, Any]) -> Iterable[Problem]:
    semi, body = 0.5 * w["span_m"], w["center_body_semispan_m"]
    if not body < semi:
        yield ("wing", "center_body_semispan_m"), f"{body} m must be less than the semispan span_m/2 = {semi:g} m"
    if not w["transition_m"] < body:
        yield (
            ("wing", "transition_m"),
            (
                f"{w['transition_m']} m must be less than center_body_semispan_m = {body} m "
                "(the blend ends at the body's edge)"
            ),
        )
    inner, outer = w["flaperon"]["inner_y_m"], w["flaperon"]["outer_y_m"]
    if not inner < outer:
        yield ("wing", "flaperon"), f"inner_y_m = {inner} m must be less than outer_y_m = {outer} m"
    if not body <= inner:
        yield (
            ("wing", "flaperon", "inner_y_m"),
            (
                f"{inner} m is inside the centre body (|y| < center_body_semispan_m "
                f"= {body} m); the flaperons are on the outboard panels"
            ),
        )
    if not outer <= semi:
        yield ("wing", "flaperon", "outer_y_m"), f"{outer} m is beyond the semispan span_m/2 = {semi:g} m"
    at: dict[float, str] = {}
    for name, y in w["airfoils"].items():
        if not y <= semi:
            yield ("wing", "airfoils", name), f"station {y} m is outside the semispan [0, span_m/2 = {semi:g} m]"
        if y in at:
            yield ("wing", "airfoils", name), f"station {y} m is also the station of {at[y]!r}; stations must differ"
        at.setdefault(y, name)


def cross_field_errors(data: Mapping[str, Any], section: str | None = None, skip: Iterable[str] = ()) -> list[Problem]:
    """Checks across keys of an aircraft mapping (or of its ``section``), sorted: airfoil
    stations and flaperons inside the semispan, the centre body inside the span, every limits
    pair ordered (lo < hi), every nominal value inside its limits, tail and boom lighter than the
    aircraft. The keys they read must be schema-valid; a check that reads a top-level key in
    ``skip`` (one with schema errors) is left out."""
    if section is not None:
        return _sorted(_wing_errors(data)) if section == "wing" and section not in skip else []
    bad = set(skip)
    out = [] if "wing" in bad else list(_wing_errors(data["wing"]))
    limits, nominal = data.get("limits"), data.get("nominal")
    if "limits" not in bad:
        for key, pair in limits.items():
            if key != "rate_dps" and not pair[0] < pair[1]:
                out.append((("limits", key), f"range {pair!r} is not ordered: need lo < hi"))
    if not bad & {"limits", "nominal"}:
        for key in NOMINAL_KEYS:
            lo, hi = limits[key]
            if lo < hi and not lo <= nominal[key] <= hi:
                out.append((("nominal", key), f"{nominal[key]} deg is outside limits.{key} = [{lo}, {hi}]"))
    if not bad & {"mass", "mass_kg"}:
        both = data["mass"]["tail_mass_kg"] + data["mass"]["boom_mass_kg"]
        if not both < data["mass_kg"]:
            reason = f"tail_mass_kg + boom_mass_kg = {both:g} kg must be less than the aircraft's mass_kg"
            out.append((("mass",), f"{reason} = {data['mass_kg']} kg"))
    return _sorted(out)


def validate(data: Any, where: str = "aircraft", section: str | None = None) -> None:
    """Check an aircraft mapping (or its ``section``: ``"wing"``, ``"tail"``, ...) against the
    schema, then across keys; raise one :class:`AircraftError` listing every problem.

    ``where`` names the file in the messages (``<where>: <dotted key>: <reason>``). A cross-field
    check runs when the top-level keys it reads passed the schema (it relies on their types), so
    one run reports the schema errors and the cross-field errors of the other sections.
    """
    problems = schema_errors(data, section)
    invalid = {str(p[0]) for p, _ in problems if p}
    if isinstance(data, Mapping):
        problems += cross_field_errors(data, section, skip=invalid)
    if problems:
        lines = [f"{where}: {dotted(p)}: {r}" if p else f"{where}: {r}" for p, r in _sorted(problems)]
        raise AircraftError("\n".join(lines), lines)


def read_yaml_strictly(path: str | Path, shown: str) -> dict[str, Any]:
    """An aircraft file's mapping, read strictly; a YAML problem is an :class:`AircraftError`."""
    try:
        return load_yaml(path, name=shown)
    except YAMLFileError as err:  # a syntax error or a duplicate key: `<file>:<line>: <reason>`
        raise AircraftError(str(err)) from err


def read_aircraft_file(path: str | Path, *, name: str | None = None) -> dict[str, Any]:
    """The validated mapping of an aircraft YAML file, read strictly (:mod:`perchpipe.tools.strict_yaml`).

    ``name`` is how messages call the file (default: ``path``). Raises :class:`AircraftError`:
    ``<file>:<line>: <reason>`` for a YAML syntax error or a duplicate key, else every schema or
    cross-field problem, a line ``<file>: <dotted key>: <reason>`` each.
    """
    shown = str(path) if name is None else name
    data = read_yaml_strictly(path, shown)
    validate(data, shown)
    return data
