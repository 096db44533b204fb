"""Paths of the reproduction report's inputs and output, needed when the workflow is parsed: standard library only.

``workflow/rules/report.smk`` reads :func:`standard_inputs` and :data:`OUTPUT` in an environment
that may hold Snakemake alone (``snakemake --lint``), so this module imports nothing of the
scientific stack.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from perchpipe.report.reproduction.names import ARTIFACT_KINDS, MANEUVERS, REFERENCES, SIMULATION_PREFIX

__all__ = ["ARTIFACTS", "OUTPUT", "standard_inputs"]

#: Input key -> path (relative to the workflow root) of every artifact the report reads.
ARTIFACTS: dict[str, str] = {key: f"results/{kind}.parquet" for key, kind in ARTIFACT_KINDS.items()}
#: Where the workflow writes the report.
OUTPUT = "results/reproduction.md"


def standard_inputs(maneuvers: Iterable[str] = MANEUVERS, root: str | Path = "") -> dict[str, str]:
    """The input mapping of :func:`build` for a workflow rooted at ``root``.

    ``maneuvers`` are the maneuvers the config simulates (``trim.maneuvers``); only the
    dissertation's (:data:`MANEUVERS`) are read, the others are not part of the report.
    """
    base = Path(root)
    inputs = {key: str(base / path) for key, path in {**ARTIFACTS, **REFERENCES}.items()}
    for name in maneuvers:
        if name in MANEUVERS:
            inputs[f"{SIMULATION_PREFIX}{name}"] = str(base / f"results/simulation/{name}.parquet")
    return inputs
