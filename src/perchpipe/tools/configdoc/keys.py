"""The key table's cells, from the schema: keys, types, allowed values, defaults and units."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import yaml

from perchpipe.tools.configdoc.sources import Comment

#: Unit suffixes of key names (checked in this order: the longest first).
SUFFIX_UNITS: tuple[tuple[str, str], ...] = (
    ("_kgpm3", "kg/m^3"),
    ("_kgm2", "kg m^2"),
    ("_mps2", "m/s^2"),
    ("_mps", "m/s"),
    ("_dps", "deg/s"),
    ("_pas", "Pa s"),
    ("_m2", "m^2"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_kg", "kg"),
    ("_over_c", "x/c"),
    ("_s", "s"),
    ("_m", "m"),
)

_BRACKET_UNIT = re.compile(r"\[([^\[\]]+)\]\.?\s*$")


@dataclasses.dataclass(frozen=True)
class SchemaKey:
    """One key of the schema: its dotted path (``<name>`` for any key of a mapping) and entry."""

    path: tuple[str, ...]
    node: Mapping[str, Any]
    required: bool
    parent: Mapping[str, Any] | None

    @property
    def dotted(self) -> str:
        return ".".join(self.path)


def iter_keys(schema: Mapping[str, Any], prefix: tuple[str, ...] = ()) -> Iterator[SchemaKey]:
    """Every key the schema defines, depth first in the schema's order.

    ``properties`` give named keys; an ``additionalProperties`` schema (a mapping of user-chosen
    names such as ``airfoils``) gives one ``<name>`` key.
    """
    required = set(schema.get("required", ()))
    for name, node in (schema.get("properties") or {}).items():
        yield SchemaKey(prefix + (name,), node, name in required, schema)
        yield from iter_keys(node, prefix + (name,))
    extra = schema.get("additionalProperties")
    if isinstance(extra, Mapping):
        yield SchemaKey(prefix + ("<name>",), extra, False, schema)
        yield from iter_keys(extra, prefix + ("<name>",))


def _get(data: Any, path: Sequence[str]) -> tuple[bool, Any]:
    for part in path:
        if not isinstance(data, Mapping) or part not in data:
            return False, None
        data = data[part]
    return True, data


def _flow(value: Any) -> str:
    """A value in YAML flow style, on one line (``1.0e-07``, ``[0.0, 0.1]``, ``{a: 1}``)."""
    text = yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=10**9, allow_unicode=True)
    text = text.strip()
    if text.endswith("\n..."):
        text = text[: -len("\n...")]
    elif text.endswith("..."):
        text = text[:-3].strip()
    return text


def _num(x: Any) -> str:
    return _flow(x)


def _interval(node: Mapping[str, Any]) -> str:
    lo = (
        ("[", node["minimum"])
        if "minimum" in node
        else ("(", node["exclusiveMinimum"])
        if "exclusiveMinimum" in node
        else None
    )
    hi = (
        ("]", node["maximum"])
        if "maximum" in node
        else (")", node["exclusiveMaximum"])
        if "exclusiveMaximum" in node
        else None
    )
    if lo and hi:
        return f"{lo[0]}{_num(lo[1])}, {_num(hi[1])}{hi[0]}"
    if lo:
        return f"{'≥' if lo[0] == '[' else '>'} {_num(lo[1])}"
    if hi:
        return f"{'≤' if hi[0] == ']' else '<'} {_num(hi[1])}"
    return ""


def _type_of(node: Mapping[str, Any]) -> str:
    kind = node.get("type")
    if kind is None and "enum" in node:
        kinds = {type(v).__name__ for v in node["enum"]}
        kind = "string" if kinds == {"str"} else "enum"
    if kind is None and "const" in node:
        kind = type(node["const"]).__name__
    if isinstance(kind, list):
        kind = " or ".join(kind)
    if kind == "array":
        items = node.get("items") or {}
        return f"array of {_type_of(items)}" if items else "array"
    if kind == "object" and isinstance(node.get("additionalProperties"), Mapping) and not node.get("properties"):
        return f"mapping: name → {_type_of(node['additionalProperties'])}"
    return kind or "any"


def _allowed(node: Mapping[str, Any]) -> str:
    """Allowed values of a schema entry, in words: ranges, enums, sizes, conditions."""
    parts = []
    if "enum" in node:
        parts.append("one of " + ", ".join(f"`{v}`" for v in node["enum"]))
    if "const" in node:
        parts.append(f"`{node['const']}`")
    interval = _interval(node)
    if interval:
        parts.append(interval)
    if node.get("minLength"):
        parts.append("non-empty" if node["minLength"] == 1 else f"≥ {node['minLength']} characters")
    if "pattern" in node:
        parts.append(f"matches `{node['pattern']}`")
    if node.get("type") == "array" or "items" in node:
        lo, hi = node.get("minItems"), node.get("maxItems")
        if lo is not None and lo == hi:
            parts.append(f"exactly {lo} items")
        else:
            if lo:
                parts.append(f"≥ {lo} item{'s' if lo > 1 else ''}")
            if hi is not None:
                parts.append(f"≤ {hi} items")
        if node.get("uniqueItems"):
            parts.append("distinct")
        items = node.get("items") or {}
        inner = _allowed(items)
        if inner:
            parts.append(f"each {inner}")
    if node.get("minProperties"):
        parts.append(f"≥ {node['minProperties']} entr{'ies' if node['minProperties'] > 1 else 'y'}")
    names = node.get("propertyNames") or {}
    if "pattern" in names:
        parts.append(f"names match `{names['pattern']}`")
    for rule in node.get("allOf", ()):
        cond = (rule.get("if") or {}).get("properties") or {}
        then = (rule.get("then") or {}).get("required") or []
        if len(cond) == 1 and then:
            ((key, spec),) = cond.items()
            if "const" in spec:
                parts.append(f"`{'`, `'.join(then)}` required when `{key}` is `{spec['const']}`")
    return "; ".join(parts)


def unit_of(key: SchemaKey, parent_unit: str = "") -> str:
    """Unit of a key, from the schema alone (see the module docstring for the rule)."""
    name = key.path[-1]
    for suffix, unit in SUFFIX_UNITS:
        if name.endswith(suffix) and name != suffix.lstrip("_"):
            return unit
    match = _BRACKET_UNIT.search(str(key.node.get("description", "")))
    if match:
        return match.group(1).strip()
    kind = key.node.get("type")
    if parent_unit and kind in ("number", "array", None) and not key.node.get("properties"):
        return parent_unit
    if kind == "integer" or "dimensionless" in str(key.node.get("description", "")):
        return "-"
    return ""


def comment_unit(comment: Comment | None) -> str:
    """The trailing ``[unit]`` of a config.yaml inline comment (``""`` if none)."""
    match = _BRACKET_UNIT.search(comment.inline) if comment is not None else None
    return match.group(1).strip() if match else ""


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _code(text: str) -> str:
    return f"`{text}`" if text else ""


def _codes(names: Sequence[str]) -> str:
    return ", ".join(f"`{n}`" for n in names)


def _default(key: SchemaKey, parent_default: tuple[bool, Any]) -> tuple[bool, Any, bool]:
    """``(has default, value, from the parent's default)`` of a key."""
    if "default" in key.node:
        return True, key.node["default"], False
    present, value = _get(parent_default[1], key.path[-1:]) if parent_default[0] else (False, None)
    return present, value, present


def _default_cell(key: SchemaKey, default: tuple[bool, Any, bool]) -> str:
    has, value, inherited = default
    if has:
        if isinstance(value, Mapping) and not value and key.node.get("properties"):
            return ""  # `{}`: each of its keys has its own default
        return _code(_flow(value)) + (" (parent's)" if inherited else "")
    return "required" if key.required else "—"


def _config_cell(key: SchemaKey, config: Mapping[str, Any], default: tuple[bool, Any, bool]) -> str:
    if "<name>" in key.path:
        return ""
    present, value = _get(config, key.path)
    if not present:
        return "not set"
    if isinstance(value, Mapping) and key.node.get("properties"):
        return ""  # an object: its keys have their own rows
    if default[0] and value == default[1]:
        return "= default"
    return _code(_flow(value))
