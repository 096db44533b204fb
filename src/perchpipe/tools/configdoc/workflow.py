"""The workflow as Snakemake itself reads it: its rules (script, params) and its rule graph.

The configuration reference and the rerun-trigger tests take what they say about rules from here,
not from the text of the ``.smk`` files: the Snakefile is parsed by Snakemake's API (no job runs),
and the rule graph is the one ``snakemake --rulegraph`` prints for the same workflow.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["LoadedWorkflow", "RuleInfo", "load_workflow"]


@dataclass(frozen=True)
class RuleInfo:
    """One rule: its adapter script (``None`` for a rule without one, such as ``all``) and the
    params whose values are fixed when the workflow is parsed (functions of the wildcards left out)."""

    name: str
    script: Path | None
    params: Mapping[str, Any]


@dataclass(frozen=True)
class LoadedWorkflow:
    """The rules in definition order, the module-level names of the Snakefile and the rule graph
    (rule -> rules that read its outputs, ``all`` left out; ``None`` unless asked for)."""

    rules: Mapping[str, RuleInfo]
    globals: Mapping[str, Any]
    graph: Mapping[str, tuple[str, ...]] | None


@contextlib.contextmanager
def _api(root: Path, config: Mapping[str, Any] | None) -> Iterator[Any]:
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

    cwd = Path.cwd()
    settings = ConfigSettings(config=dict(config)) if config else ConfigSettings()
    try:
        with SnakemakeApi(OutputSettings(quiet={"all"})) as api:
            yield api.workflow(
                resource_settings=ResourceSettings(),
                config_settings=settings,
                snakefile=root / "Snakefile",
                workdir=root,
            )
    finally:
        os.chdir(cwd)


def _rule_info(rule: Any) -> RuleInfo:
    script = None if rule.script is None else (Path(rule.basedir) / rule.script).resolve()
    params = {}
    for name in rule.params._names:
        value = getattr(rule.params, name)
        if not callable(value):
            params[name] = value
    return RuleInfo(rule.name, script, params)


_NODE = re.compile(r'^\s*(\d+)\[label = "(\w+)"', re.M)
_EDGE = re.compile(r"^\s*(\d+) -> (\d+)", re.M)


def _rule_graph(workflow_api: Any, rules: list[str]) -> dict[str, tuple[str, ...]]:
    """Parse the rule graph Snakemake prints (``--rulegraph``) into rule -> following rules."""
    from snakemake.settings.types import DAGSettings

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        workflow_api.dag(DAGSettings(print_dag_as="dot")).printrulegraph()
    dot = out.getvalue()
    labels = dict(_NODE.findall(dot))
    graph: dict[str, set[str]] = {rule: set() for rule in rules}
    for a, b in _EDGE.findall(dot):
        if labels[b] != "all":  # the dot file's edges point from a rule to the rules reading it
            graph.setdefault(labels[a], set()).add(labels[b])
    return {rule: tuple(r for r in rules if r in followers) for rule, followers in graph.items()}


def load_workflow(
    root: Path | str, *, config: Mapping[str, Any] | None = None, rule_graph: bool = False
) -> LoadedWorkflow:
    """Parse the workflow of repository ``root`` with Snakemake (``config`` overrides keys, as
    ``--config`` does); with ``rule_graph``, also build its DAG (no job runs) for the rule graph."""
    root = Path(root).resolve()
    with _api(root, config) as workflow_api:
        workflow = workflow_api._workflow  # the parsed Workflow (Snakemake's API has no public accessor)
        rules = {rule.name: _rule_info(rule) for rule in workflow.rules if rule.name != "all"}
        names = dict(workflow.globals)
        graph = _rule_graph(workflow_api, list(rules)) if rule_graph else None
    return LoadedWorkflow(rules, names, graph)
