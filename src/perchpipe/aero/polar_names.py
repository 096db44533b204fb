"""Airfoil names and polar-grid checks needed when the workflow is parsed: standard library only.

``workflow/rules/common.smk`` and :mod:`perchpipe.tools.preflight` call these before any job runs,
in an environment that may hold Snakemake alone (``snakemake --lint``), so this module imports
nothing of the scientific stack. :func:`perchpipe.aero.polars.alpha_grid` builds the grid itself.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

__all__ = ["check_alpha_grid", "is_coordinate_path"]


def is_coordinate_path(name: str) -> bool:
    """Whether an airfoil ``name`` is a coordinate file path (ends in .dat or has a directory), not a database name."""
    return name.lower().endswith(".dat") or Path(name).name != name


def check_alpha_grid(spec: Mapping[str, Any]) -> tuple[float, float, int]:
    """``(start, step, count)`` of the angles ``start, start + step, ..., stop`` (deg) of ``polar_grid.alpha_deg``.

    ``stop - start`` must be a positive whole multiple of ``step`` (to 1e-9 of a step); a
    ValueError names the key otherwise.
    """
    start, stop, step = (float(spec[k]) for k in ("start", "stop", "step"))
    if not step > 0:
        raise ValueError(f"polar_grid.alpha_deg: step must be positive, got {step}")
    if not stop > start:
        raise ValueError(f"polar_grid.alpha_deg: stop ({stop}) must exceed start ({start})")
    n = (stop - start) / step
    if abs(n - round(n)) > 1e-9 * max(1.0, n):
        raise ValueError(
            f"polar_grid.alpha_deg: stop - start = {stop - start:g} is not a whole multiple of step = {step:g}"
        )
    return start, step, int(round(n)) + 1
