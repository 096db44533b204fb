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
    "authority_both_fraction",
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
    "search_starts",
    "search_best_found_by",
    "active_bounds",
    "artificial_bounds_active",
    "on_artificial_bound",
    "flown_through",
)
#: Summary columns joined from a record's list of bound names (comma-separated, "" if none).
_JOINED = ("active_bounds", "artificial_bounds_active")
#: Summary columns taken from the record's ``search`` dict (the case's global search, issue 19).
_SEARCH = {"search_starts": "starts", "search_best_found_by": "best_found_by"}


def summary_row(record: Mapping[str, Any]) -> dict[str, Any]:
    """One case's summary row (:data:`SUMMARY_COLUMNS`) from its artifact's record. A field the
    record lacks (a record written before the global search) is None: NaN in a numeric column."""
    row = {k: record.get(k) for k in SUMMARY_COLUMNS}
    search = record.get("search")
    for column, key in _SEARCH.items():
        row[column] = search.get(key) if isinstance(search, Mapping) else None
    for column in _JOINED:
        value = record.get(column)
        row[column] = ",".join(str(v) for v in value) if isinstance(value, (list, tuple)) else value
    return row


def summary(
    *, inputs: list[str], cfg: Mapping[str, Any], output: str, orderings_output: str | None = None
) -> pd.DataFrame:
    """Entry point of rule ``trajectory_summary``: one row per case (undershoot and dive altitude
    in l, times in √(l/g), status and solver record); with ``orderings_output`` also the
    dissertation's qualitative claims checked on it (:func:`orderings`)."""
    rows = [read_parquet(p, expected="trajectories/case")[1]["extra"]["record"] for p in inputs]
    frame = pd.DataFrame([summary_row(r) for r in rows], columns=list(SUMMARY_COLUMNS))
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
                "search_starts": "starts of the case's global search (design points and hops)",
                "search_best_found_by": "starts whose fine solve reached the best within the search tolerance",
                "active_bounds": "bounds active at the optimum, comma-separated",
                "artificial_bounds_active": "the active bounds that are neither physics nor the dissertation's",
                "on_artificial_bound": "the optimum sits on an artificial bound: not counted as a result",
                "flown_through": "the climb passes the perch point (x > 0) and comes back",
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
            extra={
                "source": "docs/methods/ch3-perching.md (the dissertation's qualitative results, Figs 3.8-3.23)",
                "basis": (
                    "by search: holds on the cases' own optima; by construction: holds only with each case's "
                    "undershoot the least over its nested, less capable cases (T/W and alpha_max sweeps); "
                    "empty: does not hold, or not decided"
                ),
            },
        )
    return frame
