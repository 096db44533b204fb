"""Which rule reads which config key, and what reruns after it: taken from the workflow itself.

The keys each rule's jobs receive as ``params`` are the rules' own declaration, the table
``CONFIG_USES`` of ``workflow/rules/*.smk`` (the params are built from it); the rule graph is the
one Snakemake builds (``snakemake --rulegraph``); both are read by parsing the workflow with
Snakemake (:mod:`perchpipe.tools.configdoc.workflow`), no job runs. What neither can show (the shard
counts, keys that only some jobs read) is in the small table :data:`KEY_NOTES`.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
from collections.abc import Mapping, Sequence
from pathlib import Path

from perchpipe.tools.codehash import hash_files
from perchpipe.tools.configdoc.sources import CONFIG, RULES, SNAKEFILE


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
        "Each `trajectory` job receives the part of the section its case's solve depends on "
        "(`perchpipe.stages.trajectory.cases.case_settings`), so adding a case to a sweep reruns that case "
        "and, through their warm starts, its nested successors; `trajectory_summary` receives the whole "
        "section. The case lists also decide which cases exist (`perchpipe.stages.trajectory.cases.cases`)."
    ),
}


@dataclasses.dataclass(frozen=True)
class Use:
    """One config reference in a rule's params, as ``CONFIG_USES`` of the .smk files declares it: a
    config section (``"aircraft"`` also stands for the aircraft file's content), the keys used
    (``None``: all), per job the keys (``jobs``), or one entry per job (``per_entry``)."""

    section: str
    keys: frozenset[str] | None = None
    jobs: Mapping[str, frozenset[str]] | None = None
    per_entry: bool = False


def downstream(rules: Sequence[str] | set[str], graph: Mapping[str, Sequence[str]]) -> list[str]:
    """Rules that read, directly or not, the outputs of ``rules`` (not including them), in the
    order of ``graph`` (rule -> rules that read its outputs, :attr:`RuleData.graph`)."""
    seen: set[str] = set()
    todo = list(rules)
    while todo:
        for nxt in graph.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return [rule for rule in graph if rule in seen and rule not in rules]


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
    order = list(uses)
    return sorted(found, key=lambda item: order.index(item[0]))


def _fmt_consumers(found: Sequence[tuple[str, tuple[str, ...]]]) -> str:
    def qualifier(jobs: tuple[str, ...]) -> str:
        if not jobs:
            return ""
        if jobs[0].startswith("one job"):
            return f" ({jobs[0]})"
        return f" ({', '.join(jobs)} only)"

    return ", ".join(f"`{rule}`" + qualifier(jobs) for rule, jobs in found)


def _in_pipeline_order(rules: Sequence[str] | set[str], order: Sequence[str]) -> list[str]:
    """``rules`` in the workflow's order of definition."""
    order = list(order)
    return sorted(set(rules), key=lambda r: (order.index(r) if r in order else len(order), r))


def aircraft_consumers(top_key: str, uses: Mapping[str, list[Use]]) -> list[str]:
    """Rules whose params carry the top-level key ``top_key`` of the aircraft file."""
    return [
        rule
        for rule, rule_uses in uses.items()
        if any(u.section == "aircraft" and (u.keys is None or top_key in u.keys) for u in rule_uses)
    ]


@dataclasses.dataclass(frozen=True)
class RuleData:
    """What the reference says about rules: each rule's config :class:`Use` list (rules in their
    order of definition), the rule graph (rule -> rules that read its outputs) and the checks the
    workflow runs on the config while it is parsed (``(function, docstring)``)."""

    uses: Mapping[str, list[Use]]
    graph: Mapping[str, tuple[str, ...]]
    checks: list[tuple[str, str]]


def _use(declared: Mapping[str, object]) -> Use:
    keys, jobs = declared.get("keys"), declared.get("jobs")
    return Use(
        section=str(declared["section"]),
        keys=None if keys is None and jobs is None else frozenset(keys or ()).union(*(jobs or {}).values()),
        jobs=None if jobs is None else {job: frozenset(k) for job, k in jobs.items()},
        per_entry=bool(declared.get("per_entry", False)),
    )


def _inputs(root: Path) -> dict[str, Path]:
    files = [root / SNAKEFILE, *sorted((root / RULES).glob("*.smk")), *sorted((root / CONFIG).parent.rglob("*.yaml"))]
    return {str(p.relative_to(root)): p for p in files}


@functools.cache
def _rule_data(root: Path, _fingerprint: str) -> RuleData:
    from perchpipe.tools.configdoc.workflow import load_workflow

    wf = load_workflow(root, rule_graph=True)
    declared = wf.globals["CONFIG_USES"]
    missing = sorted(set(wf.rules) - set(declared))
    if missing:
        raise ValueError(f"{RULES}/*.smk: rule(s) {', '.join(missing)} have no CONFIG_USES entry")
    uses = {rule: [_use(u) for u in declared[rule]] for rule in wf.rules}
    checks = [
        (name, " ".join((fn.__doc__ or "").split()))
        for name, fn in wf.globals.items()
        if name.startswith("check_")
        and inspect.isfunction(fn)
        and fn.__code__.co_filename.endswith(".smk")
        and len(inspect.signature(fn).parameters) == 1  # check_x(config), called at parse time
    ]
    assert wf.graph is not None
    return RuleData(uses, wf.graph, checks)


def rule_data(root: Path | str) -> RuleData:
    """:class:`RuleData` of the workflow in ``root`` (parsed once per content of its Snakefile,
    rule files and config files)."""
    root = Path(root).resolve()
    return _rule_data(root, hash_files(_inputs(root)))


def rule_params(root: Path | str) -> dict[str, list[Use]]:
    """For every rule, in the workflow's order, the config its ``params`` get (``CONFIG_USES``)."""
    return dict(rule_data(root).uses)
