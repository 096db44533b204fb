"""Tabulated section polars at the lifting line's stations, for the nonlinear section iteration (1.27).

:class:`SectionTables` holds c_l, c_d, c_m per variant (e.g. a flap setting) and station on a
uniform α grid, with the smoothed local lift slope that linearises (1.27) in
:meth:`perchpipe.aero.liftingline.LiftingLineSystem.solve_sections`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import uniform_filter1d

FloatArray = NDArray[np.float64]

__all__ = ["SectionTables"]


@dataclass(frozen=True, eq=False)
class SectionTables:
    """Section polars at a system's stations, on a uniform α grid (for :meth:`solve_sections`).

    ``cl``, ``cd``, ``cm`` are ``(k, m, na)``: k variants (e.g. flap settings), m stations,
    na angles ``alpha_rad`` (uniform, increasing). Angles outside the grid are clamped to it;
    :attr:`perchpipe.aero.liftingline.LiftingLineResult.in_polar_range` reports such cases.
    """

    alpha_rad: FloatArray
    cl: FloatArray
    cd: FloatArray
    cm: FloatArray

    def __post_init__(self) -> None:
        a = np.asarray(self.alpha_rad, dtype=float)
        if a.ndim != 1 or a.size < 2:
            raise ValueError("SectionTables: alpha_rad must be a 1-D grid of at least 2 angles")
        step = np.diff(a)
        if np.any(step <= 0) or not np.allclose(step, step[0], rtol=1e-9, atol=0):
            raise ValueError("SectionTables: alpha_rad must be uniform and increasing")
        for name in ("cl", "cd", "cm"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.ndim != 3 or arr.shape[2] != a.size:
                raise ValueError(f"SectionTables: {name} must be (variants, stations, {a.size}), got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"SectionTables: {name} has non-finite values")
        # The local slope that linearises (1.27) is taken from c_l averaged over ±1°: the raw
        # gradient of tabulated (e.g. NeuralFoil) polars is noisy near stall and makes the
        # fixed-point iteration cycle between table cells.
        half = max(1, int(round(np.radians(1.0) / step[0])))
        smooth = uniform_filter1d(np.asarray(self.cl, dtype=float), 2 * half + 1, axis=2, mode="nearest")
        object.__setattr__(self, "_slope", np.gradient(smooth, a, axis=2))

    def _index(self, alpha_rad: FloatArray) -> tuple[FloatArray, FloatArray]:
        a0, da = self.alpha_rad[0], self.alpha_rad[1] - self.alpha_rad[0]
        pos = np.clip((alpha_rad - a0) / da, 0.0, self.alpha_rad.size - 1.000001)
        i = np.floor(pos).astype(int)
        return i, pos - i

    def _lerp(self, table: FloatArray, variant: FloatArray, i: FloatArray, f: FloatArray) -> FloatArray:
        station = np.arange(table.shape[1])[None, :]
        k = variant[:, None]
        return table[k, station, i] * (1.0 - f) + table[k, station, i + 1] * f

    def lift_and_slope(self, alpha_rad: FloatArray, variant: FloatArray) -> tuple[FloatArray, FloatArray]:
        """c_l and dc_l/dα (per rad) at ``alpha_rad`` (n, m) for each case's variant (n,)."""
        i, f = self._index(alpha_rad)
        return self._lerp(self.cl, variant, i, f), self._lerp(self._slope, variant, i, f)

    def evaluate(self, alpha_rad: FloatArray, variant: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """c_l, c_d, c_m at ``alpha_rad`` (n, m)."""
        i, f = self._index(alpha_rad)
        return tuple(self._lerp(t, variant, i, f) for t in (self.cl, self.cd, self.cm))  # type: ignore[return-value]
