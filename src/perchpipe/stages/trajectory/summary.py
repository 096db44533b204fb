"""Entry point of rule ``trajectory_summary``: one row per case, and the claims checked on it."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

from perchpipe.stages.trajectory.claims import orderings
from perchpipe.tools.io import read_parquet, write_parquet

SUMMARY_COLUMNS = (
    "name",
    "kind",
    "group",
    "cg",
    "thrust_to_weight",
    "alpha_max_deg",
    "final_speed",
    "undershoot",
    "undershoot_m",
    "dive_altitude",
    "start_speed",
    "climb_time",
    "dive_time",
    "status",
    "success",
    "dive_status",
    "dive_success",
    "iterations",
    "constraint_violation",
    "resimulation_defect",
    "method",
    "climb_only_undershoot",
    "authority_both_fraction",
    "start",
    "climb_local_defect",
    "dive_local_defect",
    "climb_local_defect_mixing",
    "dive_local_defect_mixing",
    "mesh_tolerance_met",
    "mesh_passes",
    "dive_intervals",
    "climb_intervals",
    "dive_start_speed",
    "dive_start_thrust_to_weight",
    "weighted_dive_altitude",
    "round",
    "round2",
    "round1_undershoot",
)


def summary(
    *, inputs: list[str], cfg: Mapping[str, Any], output: str, orderings_output: str | None = None
) -> pd.DataFrame:
    """Entry point of rule ``trajectory_summary``: one row per case (undershoot and dive altitude
    in l, times in √(l/g), status and solver record); with ``orderings_output`` also the
    dissertation's qualitative claims checked on it (:func:`orderings`)."""
    rows = [read_parquet(p, expected="trajectories/case")[1]["extra"]["record"] for p in inputs]
    frame = pd.DataFrame([{k: r.get(k) for k in SUMMARY_COLUMNS} for r in rows], columns=list(SUMMARY_COLUMNS))
    write_parquet(
        frame,
        output,
        artifact="trajectories/summary",
        config_slice={"trajectories": cfg},
        extra={
            "units": {
                "undershoot": "l",
                "dive_altitude": "l",
                "weighted_dive_altitude": "l (before the lexicographic stage)",
                "start_speed": "sqrt(g l)",
                "climb_time": "sqrt(l/g)",
                "dive_time": "sqrt(l/g)",
                "undershoot_m": "m",
                "climb_only_undershoot": "l",
                "authority_both_fraction": "-",
                "climb_local_defect": "largest per-interval RK45 defect of V, gamma, q, theta, x, h (their units)",
                "dive_local_defect": "as climb_local_defect, for the dive",
                "climb_local_defect_mixing": "largest per-interval RK45 defect of the mixing states (-)",
                "dive_local_defect_mixing": "as climb_local_defect_mixing, for the dive",
                "mesh_tolerance_met": "every interval within trajectories.mesh_refinement.tolerance",
                "mesh_passes": "mesh refinement passes (0: the configured meshes)",
                "dive_intervals": "-",
                "climb_intervals": "-",
                "dive_start_speed": "sqrt(g l): the level trim the dive starts from",
                "dive_start_thrust_to_weight": "-",
                "round": "1, or 2: the second round of a c.g. group (aircraft.cg_second_round)",
                "round2": "round 1 kept, or improved (by the start named in start)",
                "round1_undershoot": "l",
            }
        },
    )
    if orderings_output is not None:
        claims = orderings(frame, cfg["baseline"])
        write_parquet(
            claims,
            orderings_output,
            artifact="trajectories/orderings",
            config_slice={"trajectories": cfg},
            extra={"source": "docs/methods/ch3-perching.md (the dissertation's qualitative results, Figs 3.8-3.23)"},
        )
    return frame
