"""Generate ``config/README.md``, the configuration reference, from the config schema.

Run ``python -m perchpipe.tools.configdoc`` in the repository to rewrite the file (atomically), or
``python -m perchpipe.tools.configdoc --check`` to exit 1 with a one-line message when it is out of date.

Where each column of the reference comes from:

* **key, type, allowed values, default, description**: ``workflow/schemas/config.schema.yaml``,
  the file the workflow validates the config against. Its ``description`` fields are the chosen
  source of the descriptions: they cover every key but a few leaves and say more than the inline
  comments of ``config/config.yaml``, which cover only the keys the default study spells out (no
  comment at all for optional keys such as ``airfoils.<name>.path``). Only where the schema entry
  has no description does the reference fall back to the key's ``config.yaml`` comment, marked
  with :data:`FROM_COMMENT`.
* **unit**: from the schema as well, by one rule (:func:`unit_of`): the unit suffix of the key's
  name (``_deg``, ``_m``, ``_mps``, ... -- the schema's stated convention), else a trailing
  ``[unit]`` in its description (the convention of the nondimensional ``trajectories`` section),
  else the unit of the grid or mapping it belongs to; integers and keys described as
  dimensionless are ``-``. Where that gives nothing, the ``[unit]`` of the ``config.yaml`` comment
  is used, marked the same way (:func:`comment_unit`). ``tests/test_configdoc.py`` checks that the
  two sources never disagree where both state a unit.
* **config.yaml**: the value the default study sets (``= default`` when it is the schema's).
* **used by**: parsed from ``workflow/rules/*.smk`` (:func:`rule_params`): each rule receives the
  config it uses as ``params`` -- ``config["<section>"]``, ``config_slice(<keys>,
  section=...)``, the ``WING_STUDY_KEYS`` table of the wing study, or the aircraft file
  (``AIRCRAFT``) -- through helper functions of ``common.smk``. What the params cannot show (the
  shard counts, keys that only some jobs of a rule read) is in the small table :data:`KEY_NOTES`.
* **what reruns downstream**: the rule graph :data:`RULE_GRAPH` (which rule reads which rule's
  outputs), a table checked against ``snakemake --rulegraph`` by the tests.
* **validation example**: produced by running invalid configs through the validator the
  ``Snakefile`` calls (``snakemake.utils.validate``), so the message shown is the real one.

The aircraft file (``config/aircraft/*.yaml``) has a schema of its own,
``src/perchpipe/schemas/aircraft.schema.yaml`` (:mod:`perchpipe.aircraft.schema`), so its section
lists the file's keys with their type, range, unit and description from that schema and the
comments written beside them in the file (a small line-based reader, :func:`read_comments`).
"""

from __future__ import annotations

import argparse
import ast
import copy
import dataclasses
import re
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    "KEY_NOTES",
    "OUTPUT",
    "RULE_GRAPH",
    "FROM_COMMENT",
    "check",
    "comment_unit",
    "consumers",
    "downstream",
    "iter_keys",
    "main",
    "read_comments",
    "render",
    "rule_params",
    "unit_of",
    "validation_examples",
    "write",
]

#: Repository-relative paths the reference is generated from and written to.
SCHEMA = "workflow/schemas/config.schema.yaml"
CONFIG = "config/config.yaml"
OUTPUT = "config/README.md"
RULES = "workflow/rules"
SNAKEFILE = "Snakefile"
AIRCRAFT_SCHEMA = "src/perchpipe/schemas/aircraft.schema.yaml"

COMMAND = "python -m perchpipe.tools.configdoc"

#: Rule graph of the workflow: rule -> rules that read its outputs (``snakemake --rulegraph``,
#: without ``all``). ``trajectory`` reads its own outputs: an aircraft case is warm-started from the
#: optimum of its nested predecessor (the same case at the next lower T/W or alpha_max);
#: ``trajectory_round1`` is the first round of the cases that differ in their c.g. alone, which
#: start from each other's optima (``trajectories.aircraft.cg_second_round``).
RULE_GRAPH: dict[str, tuple[str, ...]] = {
    "wing_study": ("figures_wing_study", "reproduction"),
    "figures_wing_study": (),
    "airfoil_polars": ("figures_polars", "aero_table_shard"),
    "figures_polars": (),
    "aero_table_shard": ("aero_table_gather",),
    "aero_table_gather": (
        "figures_aero",
        "trim_sweep",
        "stability",
        "simulate",
        "trajectory",
        "trajectory_round1",
        "reproduction",
    ),
    "figures_aero": (),
    "trim_sweep": ("figures_trim", "stability", "simulate", "trajectory", "trajectory_round1", "reproduction"),
    "figures_trim": (),
    "stability": ("figures_stability", "reproduction"),
    "figures_stability": (),
    "simulate": ("figures_simulate", "reproduction"),
    "figures_simulate": (),
    "trajectory": ("trajectory", "trajectory_round1", "trajectory_summary", "figures_trajectory"),
    "trajectory_round1": ("trajectory", "trajectory_round1"),
    "trajectory_summary": ("figures_trajectory", "reproduction"),
    "figures_trajectory": (),
    "reproduction": (),
}


@dataclasses.dataclass(frozen=True)
class KeyNote:
    """What the params parser cannot see about a key: a note, and optionally the rules it reruns
    directly when they differ from the parsed ones (``rules=()``: none) or the jobs of the parsed
    rules that receive it (``jobs``)."""

    note: str
    rules: tuple[str, ...] | None = None
    jobs: str | None = None  # only these jobs of the parsed consumers receive the key


#: Key-level facts the rules' params do not show, by dotted path (``<name>`` for any mapping
#: key). The note is printed in its key's row; ``rules``, if given, replace the parsed consumers of
#: the key and of everything below it.
KEY_NOTES: dict[str, KeyNote] = {
    "seed": KeyNote("No job receives it as params, so changing it reruns nothing."),
    "airfoils": KeyNote(
        "Each key is one `airfoil_polars` job (`results/polars/<key>.parquet`); adding or removing one "
        "changes the input set of `figures_polars`."
    ),
    "airfoils.<name>.hinge_x_over_c": KeyNote("Dropped from the params of a `source: file` entry (no rerun there)."),
    "polar_grid": KeyNote("Only the jobs of `source: neuralfoil` airfoils receive it."),
    "aircraft": KeyNote(
        "The jobs receive the file's content, not its path: pointing at a copy with the same content "
        "(comments aside) reruns nothing. `wing` and `tail` reach the aero tables, the whole file the "
        "rest (see [The aircraft file](#the-aircraft-file))."
    ),
    "aero": KeyNote(
        "`aero.wingbody.*` reaches only the wing-body jobs, `aero.tail.*` only the tail jobs; the other keys both."
    ),
    "aero.wingbody": KeyNote("", jobs="wing-body jobs"),
    "aero.tail": KeyNote("", jobs="tail jobs"),
    "aero.wingbody.shards": KeyNote(
        "Not in any job's params: it sets the `scattergather` split of the Snakefile, so the "
        "wing-body shard jobs get new names and run, `aero_table_gather` (new input set) reruns, and "
        "so does what is downstream of the table; the numbers do not change.",
        rules=("aero_table_shard", "aero_table_gather"),
    ),
    "aero.tail.shards": KeyNote(
        "As `aero.wingbody.shards`, for the tail table.", rules=("aero_table_shard", "aero_table_gather")
    ),
    "trim.maneuvers": KeyNote("Each name is also one `simulate` job (`results/simulation/<name>.parquet`)."),
    "trajectories": KeyNote(
        "Every `trajectory` job receives the whole section, so any edit here reruns every case; the "
        "case lists also decide which cases exist (`perchpipe.stages.trajectory.cases`)."
    ),
}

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


# --------------------------------------------------------------------------------------------
# sources
# --------------------------------------------------------------------------------------------


def repo_root() -> Path:
    """The repository: the current directory if it holds the schema, else this source checkout."""
    cwd = Path.cwd()
    if (cwd / SCHEMA).is_file():
        return cwd
    return Path(__file__).resolve().parents[4]


def _load_yaml(path: Path) -> Any:
    with open(path, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


@dataclasses.dataclass(frozen=True)
class Comment:
    """Comments of one key in a YAML file: the one on its line, and the block just above it."""

    inline: str = ""
    block: str = ""
    line: int = 0


_KEY_LINE = re.compile(r"^(?P<indent> *)(?P<key>[A-Za-z0-9_$.<>-]+):(?=\s|$)(?P<rest>.*)$")


def _split_comment(text: str) -> tuple[str, str]:
    """``(value, comment)`` of the rest of a YAML line: a ``#`` after whitespace, outside quotes."""
    quote = ""
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch == "#" and (i == 0 or text[i - 1] in " \t"):
            return text[:i].rstrip(), text[i + 1 :].strip()
    return text.rstrip(), ""


def read_comments(path: Path | str) -> dict[str, Comment]:
    """Comments of every key of a block-style YAML file, by dotted path.

    A small line-based reader (PyYAML drops comments): a line ``key: value  # text`` gives the
    key's inline comment; consecutive comment lines directly above a key (no blank line between)
    give its block comment, except the file's header (a block that starts on line 1). Nesting
    follows the indentation; list items (``- ...``) are skipped.
    Enough for config/config.yaml and the aircraft files, not a YAML parser.
    """
    out: dict[str, Comment] = {}
    stack: list[tuple[int, str]] = []
    block: list[str] = []
    block_start = 0
    for lineno, raw in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), start=1):
        stripped = raw.strip()
        if not stripped:
            block = []
            continue
        if stripped.startswith("#"):
            if not block:
                block_start = lineno
            block.append(stripped.lstrip("#").strip())
            continue
        match = _KEY_LINE.match(raw)
        if not match:
            block = []
            continue
        indent = len(match["indent"])
        while stack and stack[-1][0] >= indent:
            stack.pop()
        stack.append((indent, match["key"]))
        _, comment = _split_comment(match["rest"])
        if block and block_start == 1:  # the file's header comment belongs to no key
            block = []
        out[".".join(k for _, k in stack)] = Comment(inline=comment, block=" ".join(block), line=lineno)
        block = []
    return out


# --------------------------------------------------------------------------------------------
# the schema
# --------------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------------
# the workflow: which rule receives which config
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Use:
    """One config reference in a rule's params: a config section (``"aircraft"`` also stands for
    the aircraft file's content), the keys used (``None``: all), per job the keys (``jobs``, from
    a literal table such as ``WING_STUDY_KEYS``), or one entry per job (``per_entry``)."""

    section: str
    keys: frozenset[str] | None = None
    jobs: Mapping[str, frozenset[str]] | None = None
    per_entry: bool = False


_RULE = re.compile(r"^rule (\w+):[ \t]*$", re.M)
_USE_RULE = re.compile(r"^use rule (\w+) as (\w+) with:[ \t]*$", re.M)
_DEF = re.compile(r"^def (\w+)\(", re.M)
_TOP = re.compile(r"^[^\s#]", re.M)


def _top_block(text: str, start: int) -> str:
    """From ``start`` to the next line that starts in column 0 (not a comment)."""
    eol = text.find("\n", start)
    if eol < 0:
        return text[start:]
    match = _TOP.search(text, eol + 1)
    return text[start : match.start()] if match else text[start:]


def _directive(block: str, name: str) -> str:
    """The body of one directive (``params:``, ``input:``) of a rule block."""
    match = re.search(rf"^([ \t]+){name}:[ \t]*\n", block, re.M)
    if not match:
        return ""
    indent = len(match.group(1).expandtabs())
    lines = []
    for line in block[match.end() :].splitlines():
        if line.strip() and len(line) - len(line.lstrip()) <= indent:
            break
        lines.append(line)
    return "\n".join(lines)


def _code_only(text: str) -> str:
    """``text`` without docstrings and ``#`` comments (their examples are not references)."""
    text = re.sub(r'"""(?:.|\n)*?"""', "", text)
    return "\n".join(_split_comment(line)[0] for line in text.splitlines())


def _smk_sources(root: Path) -> dict[str, str]:
    return {p.name: p.read_text(encoding="utf-8") for p in sorted((root / RULES).glob("*.smk"))}


def _literal_table(sources: Mapping[str, str], name: str) -> dict[str, tuple[str, ...]]:
    """A module-level ``NAME = {key: tuple-of-strings expression}`` of the .smk files, evaluated
    over string tuples, ``+`` and earlier such tuple names (e.g. ``WING_STUDY_KEYS``)."""
    env: dict[str, Any] = {}

    def ev(node: ast.AST) -> Any:
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            return node.value
        if isinstance(node, (ast.Tuple, ast.List)):
            return tuple(ev(e) for e in node.elts)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
            return ev(node.left) + ev(node.right)
        if isinstance(node, ast.Name) and node.id in env:
            return env[node.id]
        if isinstance(node, ast.Dict):
            return {ev(k): ev(v) for k, v in zip(node.keys, node.values)}
        raise ValueError(f"unsupported expression {ast.dump(node)[:60]}")

    for text in sources.values():
        for match in re.finditer(r"^([A-Z_]+) = ", text, re.M):
            lines = text[match.start() :].splitlines()
            tree = None
            for n in range(1, min(len(lines), 200) + 1):  # the shortest chunk that parses
                try:
                    tree = ast.parse("\n".join(lines[:n]))
                    break
                except SyntaxError:
                    continue
            for stmt in tree.body if tree is not None else ():
                if isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 and isinstance(stmt.targets[0], ast.Name):
                    try:
                        env[stmt.targets[0].id] = ev(stmt.value)
                    except ValueError:
                        pass
    if name not in env:
        raise ValueError(f"{RULES}/*.smk: no literal table {name}")
    return env[name]


def rule_params(root: Path | str | None = None) -> dict[str, list[Use]]:
    """For every rule of ``workflow/rules/*.smk``, in file order, the config its ``params`` get.

    The params block of each rule is read together with the bodies of the helper functions it
    names (defined in any .smk, mostly common.smk), recursively, without docstrings and comments.
    A ``use rule X as Y with:`` rule gets X's params unless its ``with:`` block sets its own.
    Recognised: ``config["X"]`` (the whole section; ``config["X"][wildcards.w]``: one entry per
    job), ``config_slice("a", "b", section="X")`` (those keys), ``config_slice(*TABLE[...],
    section="X")`` (each job's keys from the literal table TABLE), and ``AIRCRAFT``, the aircraft
    file: all of it in ``canonical(AIRCRAFT)``, else the keys quoted in the same function.
    """
    root = Path(root) if root is not None else repo_root()
    sources = _smk_sources(root)
    helpers: dict[str, str] = {}
    for text in sources.values():
        for match in _DEF.finditer(text):
            helpers[match.group(1)] = _code_only(_top_block(text, match.start()))

    def params_uses(block: str) -> list[Use]:
        seen: set[str] = set()
        todo = [_code_only(_directive(block, "params"))]
        uses: list[Use] = []
        while todo:
            chunk = todo.pop()
            uses.extend(_uses(chunk, sources))
            for ident in re.findall(r"\b([a-z_][a-z0-9_]*)\b", chunk):
                if ident in helpers and ident not in seen:
                    seen.add(ident)
                    todo.append(helpers[ident])
        return uses

    out: dict[str, list[Use]] = {}
    for text in sources.values():
        for match in _RULE.finditer(text):
            out[match.group(1)] = params_uses(_top_block(text, match.start()))
    for text in sources.values():
        for match in _USE_RULE.finditer(text):
            block = _top_block(text, match.start())
            base, name = match.group(1), match.group(2)
            out[name] = params_uses(block) if _directive(block, "params") else list(out.get(base, []))
    return out


def _uses(text: str, sources: Mapping[str, str]) -> list[Use]:
    """The config references of one chunk of code (a params block or a helper's body)."""
    uses: list[Use] = []
    for call in re.finditer(r"config_slice\(([^)]*)\)", text):
        args = call.group(1)
        section = re.search(r"section\s*=\s*[\"'](\w+)[\"']", args)
        if section is None:  # e.g. the helper's own signature
            continue
        table = re.match(r"\s*\*([A-Z_]+)\[", args)
        if table:
            jobs = {job: frozenset(keys) for job, keys in _literal_table(sources, table.group(1)).items()}
            uses.append(Use(section.group(1), keys=frozenset().union(*jobs.values()), jobs=jobs))
        else:
            positional = args[: section.start()]
            uses.append(Use(section.group(1), keys=frozenset(re.findall(r"[\"'](\w+)[\"']", positional))))
    for ref in re.finditer(r"\bconfig\[[\"'](\w+)[\"']\](\[wildcards\.\w+\])?", text):
        uses.append(Use(ref.group(1), per_entry=bool(ref.group(2))))
    if re.search(r"\bAIRCRAFT\b", text):
        if re.search(r"canonical\(\s*AIRCRAFT\s*\)", text):
            uses.append(Use("aircraft"))
        else:
            uses.append(Use("aircraft", keys=frozenset(re.findall(r"[\"'](\w+)[\"']", text))))
    return uses


def downstream(rules: Sequence[str] | set[str]) -> list[str]:
    """Rules that read, directly or not, the outputs of ``rules`` (not including them), in the
    order of :data:`RULE_GRAPH`."""
    seen: set[str] = set()
    todo = list(rules)
    while todo:
        for nxt in RULE_GRAPH.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return [rule for rule in RULE_GRAPH if rule in seen and rule not in rules]


def consumers(path: Sequence[str], uses: Mapping[str, list[Use]]) -> list[tuple[str, tuple[str, ...]]]:
    """Rules whose params carry the config key ``path``: ``(rule, jobs)``, ``jobs`` empty when
    every job of the rule gets it. A :data:`KEY_NOTES` entry with ``rules`` overrides."""
    path = tuple(path)
    notes = [KEY_NOTES[k] for k in (".".join(path[:n]) for n in range(len(path), 0, -1)) if k in KEY_NOTES]
    only = next(((n.jobs,) for n in notes if n.jobs), ())
    override = next((n.rules for n in notes if n.rules is not None), None)
    if override is not None:
        return [(rule, only) for rule in override]
    found = []
    for rule, rule_uses in uses.items():
        hits = [
            u for u in rule_uses if u.section == path[0] and (u.keys is None or len(path) == 1 or path[1] in u.keys)
        ]
        if not hits:
            continue
        jobs: set[str] = set()
        if len(path) > 1 and all(u.per_entry for u in hits):
            found.append((rule, ("one job per entry, each with its own",)))
            continue
        for use in hits:
            if use.jobs is None or len(path) == 1:
                jobs = set()
                break
            some = {job for job, keys in use.jobs.items() if path[1] in keys}
            if len(some) == len(use.jobs):
                jobs = set()
                break
            jobs |= some
        found.append((rule, tuple(sorted(jobs)) or only))
    order = list(RULE_GRAPH)
    return sorted(found, key=lambda item: order.index(item[0]) if item[0] in order else len(order))


def _fmt_consumers(found: Sequence[tuple[str, tuple[str, ...]]]) -> str:
    def qualifier(jobs: tuple[str, ...]) -> str:
        if not jobs:
            return ""
        if jobs[0].startswith("one job"):
            return f" ({jobs[0]})"
        return f" ({', '.join(jobs)} only)"

    return ", ".join(f"`{rule}`" + qualifier(jobs) for rule, jobs in found)


def _in_pipeline_order(rules: Sequence[str] | set[str]) -> list[str]:
    order = list(RULE_GRAPH)
    return sorted(set(rules), key=lambda r: (order.index(r) if r in order else len(order), r))


def aircraft_consumers(top_key: str, uses: Mapping[str, list[Use]]) -> list[str]:
    """Rules whose params carry the top-level key ``top_key`` of the aircraft file."""
    return _in_pipeline_order(
        [
            rule
            for rule, rule_uses in uses.items()
            if any(u.section == "aircraft" and (u.keys is None or top_key in u.keys) for u in rule_uses)
        ]
    )


# --------------------------------------------------------------------------------------------
# validation examples
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Example:
    """One invalid edit of the default config and the validator's message."""

    title: str
    yaml_edit: str
    message: str
    elide_after: int | None = None  # show only this many lines, then the "On instance" line


def _invalid_configs(config: Mapping[str, Any]) -> list[tuple[str, str, dict[str, Any], int | None]]:
    out = []
    bad = copy.deepcopy(dict(config))
    value = yaml.safe_load("1e-8")  # YAML 1.1: no dot, no exponent sign -> a string
    bad.setdefault("simulation", {})["rtol"] = value
    out.append(
        ("A float written without a point (YAML 1.1 reads `1e-8` as a string)", "simulation:\n  rtol: 1e-8", bad, None)
    )
    bad = copy.deepcopy(dict(config))
    bad.setdefault("wing_study", {})["m"] = 2
    out.append(("A value out of range", "wing_study:\n  m: 2", bad, None))
    bad = copy.deepcopy(dict(config))
    stab = dict(bad.get("stability") or {})
    stab["fd_step"] = stab.pop("fd_step_deg", 0.01)
    bad["stability"] = stab
    out.append(
        (
            "A misspelt key (the message then also prints the section's whole schema, cut here)",
            "stability:\n  fd_step: 0.01",
            bad,
            2,
        )
    )
    return out


def validation_examples(
    root: Path | str | None = None, schema_path: Path | str | None = None, config: Mapping[str, Any] | None = None
) -> list[Example]:
    """Invalid edits of the default config run through ``snakemake.utils.validate`` -- the
    function the Snakefile calls -- with the message it raises (``str`` of its WorkflowError)."""
    from snakemake.utils import validate

    root = Path(root) if root is not None else repo_root()
    schema_path = Path(schema_path) if schema_path is not None else root / SCHEMA
    config = config if config is not None else _load_yaml(root / CONFIG)
    examples = []
    for title, edit, bad, elide in _invalid_configs(config):
        try:
            validate(bad, str(schema_path))
        except Exception as exc:  # snakemake's WorkflowError
            examples.append(Example(title, edit, str(exc), elide))
        else:
            raise AssertionError(f"the validator accepted the invalid config of example {title!r}")
    return examples


def _shown_message(example: Example) -> str:
    """The message as shown: whole, or its first ``elide_after`` lines, ``…`` and the lines from
    the last ``On instance`` on."""
    if example.elide_after is None:
        return example.message
    lines = example.message.splitlines()
    tail = [i for i, line in enumerate(lines) if line.startswith("On instance")]
    return "\n".join(lines[: example.elide_after] + ["…"] + (lines[tail[-1] :] if tail else []))


def _validate_line(root: Path) -> int:
    for lineno, line in enumerate((root / SNAKEFILE).read_text(encoding="utf-8").splitlines(), start=1):
        if re.match(r"\s*validate\(config,", line):
            return lineno
    return 0


def _cross_checks(root: Path) -> list[tuple[str, str]]:
    """``(function, docstring)`` of the ``check_*`` functions of the .smk files that the workflow
    calls at parse time."""
    sources = _smk_sources(root)
    calls = (root / SNAKEFILE).read_text(encoding="utf-8") + "".join(sources.values())
    out = []
    for text in sources.values():
        for match in re.finditer(r"^def (check_\w+)\([^)]*\):\n\s+\"\"\"(.*?)\"\"\"", text, re.M | re.S):
            name = match.group(1)
            if re.search(rf"^{name}\(config\)", calls, re.M):
                out.append((name, " ".join(match.group(2).split())))
    return out


# --------------------------------------------------------------------------------------------
# rendering
# --------------------------------------------------------------------------------------------


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _code(text: str) -> str:
    return f"`{text}`" if text else ""


def _codes(names: Sequence[str]) -> str:
    return ", ".join(f"`{n}`" for n in names)


#: Marker of a unit or description taken from config/config.yaml because the schema has none.
FROM_COMMENT = "†"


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


def _section_rows(
    keys: list[SchemaKey], config: Mapping[str, Any], comments: Mapping[str, Comment], uses: Mapping[str, list[Use]]
) -> list[str]:
    rows = [
        "| key | type | allowed | default | config.yaml | unit | description | used by |",
        "|---|---|---|---|---|---|---|---|",
    ]
    units: dict[tuple[str, ...], str] = {}
    defaults: dict[tuple[str, ...], tuple[bool, Any, bool]] = {}
    for key in keys:
        comment = comments.get(key.dotted)
        unit = unit_of(key, units.get(key.path[:-1], "").rstrip(FROM_COMMENT))
        if not unit and comment_unit(comment) and not key.node.get("properties"):
            unit = comment_unit(comment) + FROM_COMMENT
        units[key.path] = unit
        default = defaults[key.path] = _default(key, defaults.get(key.path[:-1], (False, None, False)))
        description = " ".join(str(key.node.get("description", "")).split())
        if not description and comment is not None and comment.inline:
            description = f"{comment.inline} {FROM_COMMENT}"
        if not description and key.path[-1] == "<name>":
            description = f"One entry of `{'.'.join(key.path[:-1])}`."
        elif not description:
            description = f"No description in the schema; see `{'.'.join(key.path[:-1])}`."
        note = KEY_NOTES.get(key.dotted)
        if note is not None and note.note:
            description = f"{description} {note.note}".strip()
        rows.append(
            "| "
            + " | ".join(
                _cell(c)
                for c in (
                    f"`{key.dotted}`",
                    _type_of(key.node),
                    _allowed(key.node),
                    _default_cell(key, default),
                    _config_cell(key, config, default),
                    unit,
                    description,
                    _fmt_consumers(consumers(key.path, uses)) or "none",
                )
            )
            + " |"
        )
    return rows


def _replaced_mappings(keys: Sequence[SchemaKey]) -> list[str]:
    """Keys whose value is a mapping of user-chosen names with a default (replaced as a whole)."""
    return [
        k.dotted
        for k in keys
        if "default" in k.node
        and isinstance(k.node.get("additionalProperties"), Mapping)
        and not k.node.get("properties")
        and "<name>" not in k.path
    ]


def render(
    root: Path | str | None = None, *, schema_path: Path | str | None = None, config_path: Path | str | None = None
) -> str:
    """The text of config/README.md for the repository ``root`` (optionally another schema or
    config file, e.g. a modified copy)."""
    root = Path(root) if root is not None else repo_root()
    schema_path = Path(schema_path) if schema_path is not None else root / SCHEMA
    config_path = Path(config_path) if config_path is not None else root / CONFIG
    schema = _load_yaml(schema_path)
    config = _load_yaml(config_path) or {}
    comments = read_comments(config_path)
    uses = rule_params(root)
    keys = list(iter_keys(schema))
    sections = [k.path[0] for k in keys if len(k.path) == 1]
    examples = validation_examples(root, schema_path, config)
    aircraft_path = str(
        config.get("aircraft") or (schema.get("properties", {}).get("aircraft") or {}).get("default", "")
    )

    out: list[str] = []
    add = out.append
    add(f"<!-- generated by `{COMMAND}`; do not edit -->")
    add("")
    add("# Configuration reference")
    add("")
    add(
        f"> Generated by `{COMMAND}`; do not edit. Built from `{SCHEMA}` (types, ranges, defaults, "
        f"descriptions), the values in `{CONFIG}` and the params of the rules in `{RULES}/`; "
        f"`{COMMAND} --check` exits 1 if this file is out of date."
    )
    add("")
    add(" ".join(str(schema.get("description", "")).split()))
    add("")
    add("## Editing the config")
    add("")
    add(
        f"* Edit `{CONFIG}`. A key you leave out takes the schema default (the **default** column below). "
        f"A mapping of names you choose ({_codes(_replaced_mappings(keys))}) replaces its default as a whole; "
        "an object with fixed keys (such as `wing_study`) keeps the defaults of the keys you leave out."
    )
    add(
        f"* `snakemake --configfile my.yaml` merges `my.yaml` into `{CONFIG}` key by key, recursively: the keys "
        "it sets win and all others keep their values (so a mapping such as `airfoils` in `my.yaml` adds "
        "entries to the one in `config.yaml` rather than replacing it)."
    )
    add(
        "* Write floats with a digit after the point and a signed exponent: `1.0e+6`, not `1e6` "
        "(YAML 1.1 reads `1e6` as a string, and the validator rejects it; example 1 below)."
    )
    add("* Run `snakemake -n` to see what the edit reruns, then `snakemake -j2`.")
    add("")
    add("## Validation")
    add("")
    line = _validate_line(root)
    add(
        f'The Snakefile (line {line}) calls `validate(config, "{SCHEMA}")` '
        "(`snakemake.utils.validate`, which also fills in the defaults) before any job runs. An invalid value "
        f'stops Snakemake (exit status 1, no job started) with `WorkflowError in file "<workflow>/Snakefile", '
        f"line {line}:` followed by the validator's message: the line after `ValidationError:` says what is wrong, "
        "`Failed validating ... in schema[...]` quotes the schema entry it broke, and `On instance[...]` names "
        "the key. These are the real messages of three edits of the default config, made by running them "
        "through that function when this file was generated:"
    )
    add("")
    for number, example in enumerate(examples, start=1):
        add(f"{number}. {example.title}:")
        add("")
        add("   ```yaml")
        out.extend(f"   {line}" for line in example.yaml_edit.splitlines())
        add("   ```")
        add("")
        add("   ```text")
        out.extend(f"   {line}".rstrip() for line in _shown_message(example).splitlines())
        add("   ```")
        add("")
    add(
        "Checks the schema cannot express run next, still before any job, and raise a `ValueError` that names "
        "the key (functions of `workflow/rules/common.smk`):"
    )
    add("")
    for name, doc in _cross_checks(root):
        add(f"* `{name}`: {doc}")
    add(
        "* the aircraft file: `perchpipe.aircraft.airframe.aircraft_from_mapping` (the message names the file and key);"
    )
    add("* the trajectory cases: `perchpipe.stages.trajectory.cases` (the message names the case).")
    add("")
    add("## What reruns after an edit")
    add("")
    add(
        "Every job receives exactly the config it uses as Snakemake `params`, in canonical form (keys sorted, "
        "numbers as floats, so `2` and `2.0` are the same value), and `params` is one of the `rerun-triggers` "
        "of `profiles/default/config.yaml`. A changed value therefore reruns the jobs whose params carry it "
        "(the **used by** column; `rule (jobs only)` where only some jobs of a rule read it) and then every "
        "rule that reads their outputs, directly or not (table below). Reformatting the file, reordering keys "
        "or writing out a default reruns nothing. `snakemake -n` lists the jobs an edit would rerun, each with "
        "its reason, before you run anything."
    )
    add("")
    add("| rule | rules that read its outputs, directly or not |")
    add("|---|---|")
    for rule in RULE_GRAPH:
        add(f"| `{rule}` | {_codes(downstream([rule])) or '—'} |")
    add("")
    add("## Keys")
    add("")
    add(
        "Paths are dotted; `<name>` stands for any key of a mapping whose keys you choose (an airfoil, a "
        "maneuver). **default** is the schema's, used when the key is left out (*parent's*: the key has no "
        "default of its own but its parent's default sets it; give the parent and you must give the key). "
        "**config.yaml** is the value the default study sets. Ranges: `[a, b]` closed, `(a, b)` open. Units "
        "come from the key's name or its schema description; a unit or description marked "
        f"{FROM_COMMENT} is the inline comment of `{CONFIG}`, where the schema states none."
    )
    add("")
    for section in sections:
        section_keys = [k for k in keys if k.path[0] == section]
        add(f"### {section}")
        add("")
        if section_keys[0].node.get("type") == "object":  # its description here, not in the table
            add(" ".join(str(section_keys[0].node.get("description", "")).split()))
            add("")
            if not KEY_NOTES.get(section):
                section_keys = section_keys[1:]
        rules_here = _in_pipeline_order({rule for k in section_keys for rule, _ in consumers(k.path, uses)})
        if rules_here:
            after = downstream(rules_here)
            add(f"Read by {_codes(rules_here)}" + (f"; downstream of them: {_codes(after)}." if after else "."))
            add("")
        out.extend(_section_rows(section_keys, config, comments, uses))
        add("")
    if aircraft_path and (root / aircraft_path).is_file():
        out.extend(_aircraft_section(root, aircraft_path, uses))
    return "\n".join(out).rstrip() + "\n"


def _aircraft_section(root: Path, rel: str, uses: Mapping[str, list[Use]]) -> list[str]:
    path = root / rel
    data = _load_yaml(path) or {}
    comments = read_comments(path)
    top_keys = [str(k) for k in data]
    readers = {k: aircraft_consumers(k, uses) for k in top_keys}
    everyone = [
        r
        for r in _in_pipeline_order({r for rs in readers.values() for r in rs})
        if all(r in rs for rs in readers.values())
    ]
    partial = {k: [r for r in rs if r not in everyone] for k, rs in readers.items()}
    partial_keys = [k for k in top_keys if partial[k]]
    partial_rules = _in_pipeline_order({r for k in partial_keys for r in partial[k]})
    header = []
    for raw in path.read_text(encoding="utf-8").splitlines():
        if not raw.startswith("#"):
            break
        header.append(raw[2:] if raw.startswith("# ") else raw[1:])
    lines = ["## The aircraft file", ""]
    lines.append(
        f"`{rel}` (the file the `aircraft` key names) is checked while the workflow is parsed, before "
        "any job runs, by `perchpipe.aircraft.airframe.aircraft_from_mapping`: against its schema "
        f"`{AIRCRAFT_SCHEMA}` (types, ranges, required keys; an unknown key is an error), then across "
        "keys (airfoil stations and flaperons inside the semispan, the centre body inside the span, "
        "every `limits` pair ordered, every `nominal` value inside its limits, tail and boom lighter "
        "than the aircraft). Every problem is reported at once, a line `<file>: <dotted key>: <reason>` "
        "each, and stops the workflow. Its header:"
    )
    lines.append("")
    lines.append("```text")
    lines.extend(header)
    lines.append("```")
    lines.append("")
    sentence = f"The jobs of {_codes(everyone)} receive the whole file as params"
    if partial_keys:
        sentence += (
            f"; those of {_codes(partial_rules)} (the aero tables) only {' and '.join(f'`{k}`' for k in partial_keys)}"
        )
    after = downstream(everyone + partial_rules)
    lines.append(sentence + (f"; downstream of them: {_codes(after)}." if after else "."))
    lines.append(
        "So an edit of "
        + (
            f"{' or '.join(f'`{k}`' for k in partial_keys)} reruns the aero tables "
            "and everything after them, an edit of any other key "
            if partial_keys
            else "a key "
        )
        + f"reruns {_codes(everyone)} and what follows them."
    )
    lines.append("")
    lines.append(
        "Its keys, with type, allowed values, unit and description from the schema and the comments "
        "written beside or above them in the file (`[A]` marks an assumed value, as the header says); "
        "every key is required:"
    )
    lines.append("")
    lines.append("| key | type | allowed | value | unit | description | comment | used by |")
    lines.append("|---|---|---|---|---|---|---|---|")
    units: dict[tuple[str, ...], str] = {}

    def walk(node: Mapping[str, Any], prefix: tuple[str, ...]) -> Iterator[tuple[tuple[str, ...], Any]]:
        for name, value in node.items():
            yield prefix + (str(name),), value
            if isinstance(value, Mapping):
                yield from walk(value, prefix + (str(name),))

    for key_path, value in walk(data, ()):
        dotted = ".".join(key_path)
        comment = comments.get(dotted, Comment())
        text = " ".join(t for t in (comment.block, comment.inline) if t)
        value_cell = "" if isinstance(value, Mapping) else _code(_flow(value))
        used = _codes(readers[key_path[0]]) if len(key_path) == 1 else f"as `{key_path[0]}`"
        node, parent = _aircraft_schema_node(key_path)
        unit = units[key_path] = unit_of(SchemaKey(key_path, node, True, parent), units.get(key_path[:-1], ""))
        described = " ".join(str(node.get("description", "")).split())
        lines.append(
            "| "
            + " | ".join(
                _cell(c)
                for c in (f"`{dotted}`", _type_of(node), _allowed(node), value_cell, unit, described, text, used)
            )
            + " |"
        )
    lines.append("")
    return lines


def _aircraft_schema_node(path: Sequence[str]) -> tuple[Mapping[str, Any], Mapping[str, Any] | None]:
    """``(entry, parent entry)`` of an aircraft-file key in its schema (``$ref`` resolved);
    ``({}, None)`` for a key the schema does not know."""
    from perchpipe.aircraft.schema import schema

    root = schema()
    node: Mapping[str, Any] = root
    parent: Mapping[str, Any] | None = None
    for part in path:
        extra = node.get("additionalProperties")
        child = (node.get("properties") or {}).get(part, extra if isinstance(extra, Mapping) else None)
        if child is None:
            return {}, None
        if "$ref" in child:
            child = {**root["$defs"][child["$ref"].rsplit("/", 1)[-1]], **child}
        parent, node = node, child
    return node, parent


# --------------------------------------------------------------------------------------------
# entry point
# --------------------------------------------------------------------------------------------


def check(root: Path | str | None = None) -> str | None:
    """``None`` if config/README.md is what :func:`render` gives, else a one-line reason."""
    root = Path(root) if root is not None else repo_root()
    target = root / OUTPUT
    if not target.is_file():
        return f"{OUTPUT} is missing; run `{COMMAND}`"
    if target.read_text(encoding="utf-8") != render(root):
        return f"{OUTPUT} is out of date with {SCHEMA}, {CONFIG} or {RULES}/; run `{COMMAND}`"
    return None


def write(root: Path | str | None = None) -> Path:
    """Write config/README.md atomically (:func:`perchpipe.tools.io.atomic_path`); returns its path."""
    from perchpipe.tools.io import atomic_path

    root = Path(root) if root is not None else repo_root()
    text = render(root)
    target = root / OUTPUT
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return target


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog=COMMAND, description=f"Generate {OUTPUT}, the configuration reference, from {SCHEMA}."
    )
    parser.add_argument(
        "--check", action="store_true", help=f"do not write; exit 1 with a one-line message if {OUTPUT} is out of date"
    )
    parser.add_argument(
        "--root",
        type=Path,
        default=None,
        help="repository root (default: the current directory if it holds the schema, else this source checkout)",
    )
    args = parser.parse_args(argv)
    if args.check:
        problem = check(args.root)
        if problem:
            print(f"{COMMAND}: {problem}", file=sys.stderr)
            return 1
        return 0
    target = write(args.root)
    print(f"wrote {target}")
    return 0
