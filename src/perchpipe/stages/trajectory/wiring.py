"""The trajectory stage's DAG wiring: each rule's input and output paths.

Every case is searched on its own (issue 19): no case starts from another's optimum, so the cases
are independent jobs, and each case's search is split into batches (rule ``trajectory_search``)
gathered by rule ``trajectory``. The ``results/`` paths of the trajectory rules live here and only
here. Standard library only: Snakemake imports this module when it parses the workflow.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

#: the inputs every trajectory job reads
COMMON_INPUTS = {
    "wingbody": "results/aero/wingbody.parquet",
    "tail": "results/aero/tail.parquet",
    "trim_sweep": "results/trim/sweep.parquet",
    "calibration": "results/calibration/parameters.parquet",  # the calibrated aircraft (issue 18)
}


def case_output(name: str) -> str:
    """The artifact of case ``name``: its optimum's time histories and record."""
    return f"results/trajectories/{name}.parquet"


def search_table(name: str) -> str:
    """The local-optimum table of case ``name`` (every solve of its search)."""
    return f"results/trajectories/search/{name}.parquet"


def batch_output(name: str, batch: int) -> str:
    """Batch ``batch`` of case ``name``'s search: its rows and its best fine optimum."""
    return f"results/trajectories/search/{name}/batch{batch}.parquet"


def batch_timings(name: str, batch: int) -> str:
    """The computer times of a batch's solves (read by bench/, by no rule's output)."""
    return f"results/timings/trajectories/search/{name}/batch{batch}.json"


def batches_of(kind: str, cfg: Mapping[str, Any]) -> int:
    """How many batches a case of ``kind`` is split into (``trajectories.search.<class>.batches``)."""
    return int(cfg["search"]["point_mass" if kind == "point_mass" else "aircraft"]["batches"])


def gather_inputs(name: str, kind: str, cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Inputs of rule ``trajectory`` for case ``name``: the common inputs and its batches."""
    n = batches_of(kind, cfg)
    return {**COMMON_INPUTS, "batches": [batch_output(name, b) for b in range(n)]}


def gather_timings(name: str, kind: str, cfg: Mapping[str, Any]) -> list[str]:
    """The timing files of case ``name``'s batches: a params of rule ``trajectory``, not an input,
    so that a batch rerun with new times but the same artifact bytes does not rerun the gather."""
    return [batch_timings(name, b) for b in range(batches_of(kind, cfg))]
