"""Mesh refinement on per-interval defects: the one place that judges a mesh (Betts' scheme, simplified).

The per-interval defects come from :func:`perchpipe.ocp.resimulation.local_defects`; each group of
rows (the aircraft: flight states V, γ, q, θ, x, h; mixing states) has its own absolute tolerance.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from perchpipe.ocp.aircraft import FLIGHT_ROWS, MIXING_ROWS

FloatArray = NDArray[np.float64]
Result = TypeVar("Result")
#: the row groups judged, each against its own tolerance
DEFECT_GROUPS: tuple[tuple[int, ...], ...] = (FLIGHT_ROWS, MIXING_ROWS)
GROUP_NAMES = ("flight", "mixing")


def defect_ratio(
    defects: FloatArray, tolerance: Sequence[float], groups: Sequence[Sequence[int]] = DEFECT_GROUPS
) -> FloatArray:
    """Per interval, the largest per-interval defect of each row group over that group's tolerance, maximised."""
    ratios = [defects[:, list(rows)].max(axis=1) / tol for rows, tol in zip(groups, tolerance)]
    return np.maximum.reduce(ratios)


def phase_defect(defects: FloatArray, groups: Sequence[Sequence[int]] = DEFECT_GROUPS) -> dict[str, float]:
    """The largest per-interval defect of each row group, by name."""
    return {name: float(defects[:, list(rows)].max()) for name, rows in zip(GROUP_NAMES, groups)}


def meets(defects: FloatArray, tolerance: Sequence[float]) -> bool:
    """Every interval within the tolerance."""
    return bool(defect_ratio(defects, tolerance).max() <= 1.0)


def refine_mesh(
    tau: FloatArray, defects: FloatArray, tolerance: Sequence[float], target: float = 0.5
) -> FloatArray | None:
    """The mesh with every interval above ``target`` × tolerance (:func:`defect_ratio`) split at
    its midpoint; None if every interval is within the tolerance itself.

    Halving a Hermite–Simpson step divides a smooth interval's local error by about 32 (fifth
    order). The target below 1 leaves a margin: on the finer mesh the optimum moves a little,
    and a sharp event (a surface separating) would otherwise land just above the tolerance in a
    neighbouring interval, pass after pass."""
    ratio = defect_ratio(defects, tolerance)
    if ratio.max() <= 1.0:
        return None
    return np.sort(np.concatenate([tau, 0.5 * (tau[:-1] + tau[1:])[ratio > target]]))


def double_until_resolved(
    result: Result,
    intervals: int,
    defect: float,
    solve_on: Callable[[int, Result], Result],
    defect_of: Callable[[Result], float],
    converged: Callable[[Result], bool],
    tolerance: float,
    max_intervals: int,
) -> tuple[Result, int, float, list[Result]]:
    """Uniform refinement of an optimum on ``intervals`` whose largest per-interval defect exceeds
    ``tolerance``: ``solve_on(2n, result)`` solves again from it on twice the intervals, while the
    defect exceeds the tolerance and 2n ≤ ``max_intervals``; a solve that does not converge ends it,
    the last converged optimum kept. Returns that optimum, its intervals and defect, and every solve
    tried (for their costs). The point mass's fixed-grading meshes (the aircraft split intervals
    one by one instead, :func:`refine_mesh`)."""
    tried: list[Result] = []
    while defect > tolerance and 2 * intervals <= max_intervals:
        finer = solve_on(2 * intervals, result)
        tried.append(finer)
        if not converged(finer):
            break
        result, intervals, defect = finer, 2 * intervals, defect_of(finer)
    return result, intervals, defect, tried
