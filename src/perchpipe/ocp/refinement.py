"""Mesh refinement on per-interval defects: the one place that judges a mesh (Betts' scheme, simplified).

The per-interval defects come from :func:`perchpipe.ocp.resimulation.local_defects`; each group of
rows (the aircraft: flight states V, γ, q, θ, x, h; mixing states) has its own absolute tolerance.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from perchpipe.ocp.aircraft import FLIGHT_ROWS, MIXING_ROWS

FloatArray = NDArray[np.float64]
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
