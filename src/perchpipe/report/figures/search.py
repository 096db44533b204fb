"""Figure of one trajectory case's global search: the spread of its local optima (issue 19).

Left: a rank plot of the undershoots, each stage's solved starts sorted (coarse and fine mesh),
the design's starts, the basin hops and the dive restarts drawn with different markers, the failed solves after
them as crosses (clipped into the successful solves' range); the case's optimum (the successful
fine solve of least objective, as the search picks it) and the band of the search tolerance
above its undershoot marked. Right: the same solves, in the same ranks, as their objective's
distance above the optimum's on a log scale, where the search's tolerance (on the objective, as
the table's ``reaches_best``) is visible next to a spread of order one; a solve at the optimum is
drawn at the panel's floor. Draws frames only (a case's ``results/trajectories/search/{case}.parquet``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.ticker import MaxNLocator

from perchpipe.report.figures.style import plt

__all__ = ["STAGES", "SearchRanks", "search_ranks", "search_spread_figure"]

#: The stages of a search table, in drawing order, with their colours.
STAGES = {"coarse": "tab:grey", "fine": "tab:blue"}
_SOURCE_MARKERS = {"design": "o", "hop": "^", "dive_restart": "s"}
_SOURCE_LABELS = {"design": "design starts", "hop": "hops", "dive_restart": "dive restarts"}
#: Floor of the right panel, as a fraction of the tolerance: a solve at the optimum is drawn here.
_FLOOR_OF_TOLERANCE = 1e-3


@dataclass(frozen=True)
class SearchRanks:
    """One stage's solves in rank order: ``solved`` the successful ones sorted by undershoot (columns
    rank, start, source, undershoot, objective), ``failed`` the failed ones after them (NaN undershoots last)."""

    solved: pd.DataFrame
    failed: pd.DataFrame


def search_ranks(table: pd.DataFrame, stage: str) -> SearchRanks:
    """The rank order of ``stage``'s rows of a search table: the successful solves with a finite
    undershoot ranked 1, 2, ... by undershoot (ties by start), the failed ones (or those without an
    undershoot) ranked after them."""
    rows = table[table["stage"] == stage]
    J = rows["undershoot"].astype(float)
    good = rows["success"].astype(bool) & np.isfinite(J)
    solved = rows[good].sort_values(["undershoot", "start"], kind="stable")
    failed = rows[~good].sort_values(["undershoot", "start"], kind="stable", na_position="last")
    solved = solved.assign(rank=np.arange(1, len(solved) + 1))
    failed = failed.assign(rank=np.arange(len(solved) + 1, len(solved) + len(failed) + 1))
    solved, failed = (f.assign(objective=_objective(f)) for f in (solved, failed))
    keep = ["rank", "start", "source", "undershoot", "objective"]
    return SearchRanks(solved[keep].reset_index(drop=True), failed[keep].reset_index(drop=True))


def _optimum(table: pd.DataFrame) -> tuple[float, float]:
    """The case's optimum as (undershoot, objective): the successful fine solve of least objective
    (coarse if none is fine; the undershoot stands in for a missing objective column)."""
    ok = table[table["success"].astype(bool) & np.isfinite(table["undershoot"].astype(float))]
    fine = ok[ok["stage"] == "fine"]
    pool = fine if len(fine) else ok
    if not len(pool):
        return float("nan"), float("nan")
    objective = _objective(pool)
    i = int(np.argmin(objective))
    return float(pool["undershoot"].iloc[i]), float(objective[i])


def _objective(rows: pd.DataFrame) -> np.ndarray:
    """The rows' objective (l), or their undershoot in a table without an objective column."""
    return rows["objective" if "objective" in rows else "undershoot"].to_numpy(float)


def _limits(table: pd.DataFrame, best: float, tolerance: float) -> tuple[float, float]:
    """The left panel's undershoot range: the successful solves' and the tolerance band, padded by
    5 %, so a failed (infeasible) solve far off does not squash the spread (it is clipped into it)."""
    J = table["undershoot"].astype(float)
    J = J[table["success"].astype(bool) & np.isfinite(J)].to_numpy()
    if np.isfinite(best):
        J = np.append(J, [best, best + tolerance])
    if not J.size:
        return -1.0, 1.0
    lo, hi = float(J.min()), float(J.max())
    pad = 0.05 * ((hi - lo) or max(abs(hi), 1.0))
    return lo - pad, hi + pad


def search_spread_figure(table: pd.DataFrame, case: str, search: Mapping[str, Any]) -> plt.Figure:
    """The spread of ``case``'s local optima (see the module doc) from its search table and the
    table's ``search`` metadata (``starts``, ``best_found_by``, ``tolerance``, in l)."""
    tolerance = float(search.get("tolerance", 1e-3))
    best, best_objective = _optimum(table)
    floor = tolerance * _FLOOR_OF_TOLERANCE
    limits = _limits(table, best, tolerance)
    fig, (ax, gap_ax) = plt.subplots(1, 2, figsize=(10.0, 4.2))
    for stage, color in STAGES.items():
        ranks = search_ranks(table, stage)
        for source, marker in _SOURCE_MARKERS.items():
            pick = ranks.solved[ranks.solved["source"] == source]
            if pick.empty:
                continue
            label = f"{stage} ({_SOURCE_LABELS[source]})"
            filled = dict(color=color, marker=marker, ls="none", ms=5, mfc=color if stage == "fine" else "none")
            ax.plot(pick["rank"], pick["undershoot"], label=label, gid=f"{stage}:{source}", **filled)
            gap = np.maximum(pick["objective"].to_numpy(float) - best_objective, floor)
            gap_ax.plot(pick["rank"], gap, gid=f"gap:{stage}:{source}", **filled)
        if len(ranks.failed):
            shown = ranks.failed[np.isfinite(ranks.failed["undershoot"].astype(float))]
            missing = len(ranks.failed) - len(shown)
            note = f", {missing} without an undershoot" if missing else ""
            ax.plot(
                shown["rank"],
                np.clip(shown["undershoot"].to_numpy(float), *limits),
                "x",
                color="tab:red" if stage == "fine" else "salmon",
                ls="none",
                ms=6,
                label=f"{stage}: failed ({len(ranks.failed)}{note})",
                gid=f"{stage}:failed",
            )
    if np.isfinite(best):
        ax.axhspan(best, best + tolerance, color="tab:green", alpha=0.25, label=f"optimum + {tolerance:g} l")
        ax.axhline(best, color="tab:green", lw=1.2, label=f"optimum {best:.4g} l", gid="best")
        gap_ax.axhline(tolerance, color="tab:green", lw=1.2, ls="--", label=f"tolerance {tolerance:g} l")
        gap_ax.axhline(floor, color="0.5", lw=0.8, ls=":", label=f"at the optimum (drawn at {floor:g} l)")
    ax.set_ylim(*limits)
    ax.set_ylabel("undershoot (l); failed solves clipped to the axes")
    ax.legend(fontsize=7, loc="best")
    gap_ax.set_yscale("log")
    gap_ax.set_ylim(bottom=floor / 3)
    gap_ax.set_ylabel("objective − the optimum's (l)")
    gap_ax.legend(fontsize=7, loc="best")
    for a in (ax, gap_ax):
        a.set_xlabel("rank within its stage")
        a.xaxis.set_major_locator(MaxNLocator(integer=True))
    found, starts = search.get("best_found_by"), search.get("starts")
    fig.suptitle(f"{case}: best found by {found} of {starts} starts", fontsize=10)
    fig.tight_layout()
    return fig
