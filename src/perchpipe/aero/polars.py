"""Airfoil section polars (Ch. 2 §3): cl, cd, cm over angle of attack, flap deflection and Reynolds number.

A :class:`PolarTable` holds the coefficients on a full (flap, Re, alpha) grid, with linear
interpolation (:meth:`PolarTable.curves`, :meth:`PolarTable.evaluate`), a small-angle linear
fit (:meth:`PolarTable.linear_fit`) and the stall peak (:meth:`PolarTable.cl_max`). Tables come
from NeuralFoil (:mod:`perchpipe.aero.neuralfoil`) or from a user polar file
(:mod:`perchpipe.aero.polar_files`); the ``airfoil_polars`` stage (:mod:`perchpipe.stages.polars`)
writes them as ``results/polars/{airfoil}.parquet`` in the long form :data:`COLUMNS`.

Conventions: angles in degrees, coefficients about the quarter chord (cm positive nose up), Re
based on the chord. ``confidence`` is NeuralFoil's ``analysis_confidence`` (0..1); NaN where it is
not estimated (user polar files without a ``confidence`` column). A table with a single Reynolds
number may carry ``Re = NaN`` (a file that states none): it is then Reynolds-independent.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero.polar_names import check_alpha_grid

__all__ = ["COLUMNS", "PolarTable", "alpha_grid", "flap_effectiveness_thin_airfoil"]

#: Columns of the long-form polar frame (and of ``results/polars/{airfoil}.parquet``).
COLUMNS = ("alpha_deg", "flap_deg", "Re", "cl", "cd", "cm", "confidence")


def _axis(values: Any, name: str, *, allow_nan_single: bool = False) -> np.ndarray:
    arr = np.array(values, dtype=float).reshape(-1) if np.ndim(values) <= 1 else None
    if arr is None:
        raise ValueError(f"PolarTable: {name} must be one-dimensional, got shape {np.shape(values)}")
    if arr.size == 0:
        raise ValueError(f"PolarTable: {name} is empty")
    if allow_nan_single and arr.size == 1 and np.isnan(arr[0]):
        pass
    elif not np.all(np.isfinite(arr)):
        raise ValueError(f"PolarTable: {name} has non-finite values {arr.tolist()}")
    if arr.size > 1 and not np.all(np.diff(arr) > 0):
        raise ValueError(f"PolarTable: {name} must be strictly increasing, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


def _bracket(grid: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lower/upper grid indices and weight of the upper one, with ``x`` clamped to the grid."""
    if grid.size == 1:
        zero = np.zeros(np.shape(x), dtype=np.intp)
        return zero, zero, np.zeros(np.shape(x))
    xc = np.clip(x, grid[0], grid[-1])
    i0 = np.clip(np.searchsorted(grid, xc, side="right") - 1, 0, grid.size - 2)
    w = (xc - grid[i0]) / (grid[i0 + 1] - grid[i0])
    return i0, i0 + 1, w


@dataclasses.dataclass(frozen=True, eq=False)
class PolarTable:
    """Section coefficients on a full grid: ``cl[f, r, a]`` at ``flap_deg[f]``, ``reynolds[r]``, ``alpha_deg[a]``.

    ``alpha_deg (na,)``, ``flap_deg (nf,)`` and ``reynolds (nr,)`` are strictly increasing;
    ``cl, cd, cm`` (and ``confidence``, if given) have shape ``(nf, nr, na)``. All arrays are
    stored as read-only float arrays. ``reynolds`` may be ``[nan]`` (one Re, unknown: the table
    is then Reynolds-independent). ``source`` says where the numbers came from.
    """

    name: str
    alpha_deg: np.ndarray
    flap_deg: np.ndarray
    reynolds: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    source: str
    confidence: np.ndarray | None = None
    _stack: np.ndarray = dataclasses.field(init=False, repr=False)

    def __post_init__(self) -> None:
        alpha = _axis(self.alpha_deg, "alpha_deg")
        flap = _axis(self.flap_deg, "flap_deg")
        reynolds = _axis(self.reynolds, "reynolds", allow_nan_single=True)
        if alpha.size < 2:
            raise ValueError("PolarTable: alpha_deg needs at least two angles")
        if reynolds.size > 1 and not np.all(reynolds > 0):
            raise ValueError(f"PolarTable: reynolds must be positive, got {reynolds.tolist()}")
        shape = (flap.size, reynolds.size, alpha.size)
        arrays = {}
        for key in ("cl", "cd", "cm", "confidence"):
            value = getattr(self, key)
            if value is None and key == "confidence":
                arrays[key] = None
                continue
            arr = np.array(value, dtype=float)
            if arr.shape != shape:
                raise ValueError(
                    f"PolarTable {self.name!r}: {key} has shape {arr.shape}, expected (n_flap, n_Re, n_alpha) = {shape}"
                )
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"PolarTable {self.name!r}: {key} has non-finite values")
            arr.setflags(write=False)
            arrays[key] = arr
        for key, value in (("alpha_deg", alpha), ("flap_deg", flap), ("reynolds", reynolds), *arrays.items()):
            object.__setattr__(self, key, value)
        stack = np.stack([arrays["cl"], arrays["cd"], arrays["cm"]])
        stack.setflags(write=False)
        object.__setattr__(self, "_stack", stack)

    # ------------------------------------------------------------------ shape and frames

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(n_flap, n_Re, n_alpha)``."""
        return (self.flap_deg.size, self.reynolds.size, self.alpha_deg.size)

    @classmethod
    def from_frame(cls, df: pd.DataFrame, name: str, *, source: str = "frame") -> PolarTable:
        """Table from a long-form frame with columns ``alpha_deg, flap_deg, Re, cl, cd, cm[, confidence]``.

        The rows must cover the full grid (every flap x Re x alpha combination exactly once), in
        any order. ``flap_deg`` may be left out (one flap, 0°) and so may ``Re`` (one Reynolds
        number, unknown: NaN). A ``confidence`` column that is all NaN counts as absent.
        """
        missing = [c for c in ("alpha_deg", "cl", "cd", "cm") if c not in df.columns]
        if missing:
            raise ValueError(f"PolarTable.from_frame({name!r}): missing column(s) {', '.join(missing)}")
        frame = df.copy()
        if "flap_deg" not in frame.columns:
            frame["flap_deg"] = 0.0
        if "Re" not in frame.columns:
            frame["Re"] = np.nan
        has_conf = "confidence" in frame.columns and frame["confidence"].notna().any()
        re_vals = frame["Re"].to_numpy(dtype=float)
        if np.isnan(re_vals).any():
            if not np.isnan(re_vals).all():
                raise ValueError(f"PolarTable.from_frame({name!r}): Re is NaN on some rows only")
            frame["Re"] = -1.0  # placeholder for sorting/grouping; restored to NaN below
        frame = frame.sort_values(["flap_deg", "Re", "alpha_deg"], kind="stable")
        flaps = np.unique(frame["flap_deg"].to_numpy(dtype=float))
        res = np.unique(frame["Re"].to_numpy(dtype=float))
        alphas = np.unique(frame["alpha_deg"].to_numpy(dtype=float))
        shape = (flaps.size, res.size, alphas.size)
        keys = frame[["flap_deg", "Re", "alpha_deg"]].to_numpy(dtype=float)
        expected = np.stack(np.meshgrid(flaps, res, alphas, indexing="ij"), axis=-1).reshape(-1, 3)
        if keys.shape != expected.shape or not np.array_equal(keys, expected):
            raise ValueError(
                f"PolarTable.from_frame({name!r}): rows do not form a full grid: {len(frame)} rows "
                f"for {flaps.size} flap x {res.size} Re x {alphas.size} alpha values "
                f"(each combination must appear exactly once)"
            )
        if np.array_equal(res, [-1.0]):
            res = np.array([np.nan])

        def grid(col: str) -> np.ndarray:
            return frame[col].to_numpy(dtype=float).reshape(shape)

        return cls(
            name=name,
            alpha_deg=alphas,
            flap_deg=flaps,
            reynolds=res,
            cl=grid("cl"),
            cd=grid("cd"),
            cm=grid("cm"),
            source=source,
            confidence=grid("confidence") if has_conf else None,
        )

    def to_frame(self) -> pd.DataFrame:
        """Long form, one row per (flap, Re, alpha), sorted so: columns :data:`COLUMNS`."""
        f, r, a = np.meshgrid(self.flap_deg, self.reynolds, self.alpha_deg, indexing="ij")
        conf = self.confidence if self.confidence is not None else np.full(self.shape, np.nan)
        return pd.DataFrame(
            {
                "alpha_deg": a.ravel(),
                "flap_deg": f.ravel(),
                "Re": r.ravel(),
                "cl": self.cl.ravel(),
                "cd": self.cd.ravel(),
                "cm": self.cm.ravel(),
                "confidence": conf.ravel(),
            }
        )

    # ------------------------------------------------------------------ interpolation

    def _log_re(self, reynolds: np.ndarray) -> np.ndarray:
        if self.reynolds.size == 1:
            return np.zeros(np.shape(reynolds))  # constant in Re: the value is never used
        if np.any(~(reynolds > 0)):
            raise ValueError(f"PolarTable {self.name!r}: Reynolds numbers must be positive")
        return np.log(reynolds)

    def _interp(self, flap: np.ndarray, reynolds: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """Trilinear interpolation at broadcast points: returns ``(3, *shape)`` for cl, cd, cm."""
        flap, reynolds, alpha = np.broadcast_arrays(
            np.asarray(flap, float), np.asarray(reynolds, float), np.asarray(alpha, float)
        )
        log_grid = np.log(self.reynolds) if self.reynolds.size > 1 else self.reynolds
        f0, f1, wf = _bracket(self.flap_deg, flap)
        r0, r1, wr = _bracket(log_grid, self._log_re(reynolds))
        a0, a1, wa = _bracket(self.alpha_deg, alpha)
        s = self._stack
        out = np.zeros((3, *flap.shape))
        for fi, fw in ((f0, 1.0 - wf), (f1, wf)):
            for ri, rw in ((r0, 1.0 - wr), (r1, wr)):
                w = fw * rw
                out += (s[:, fi, ri, a0] * (1.0 - wa) + s[:, fi, ri, a1] * wa) * w
        return out

    def curves(self, flap_deg: float, reynolds: Any, alpha_deg: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``cl, cd, cm`` at one flap deflection, each ``(ns, na_out)``: ``reynolds (ns,)`` x ``alpha_deg (na_out,)``.

        Linear interpolation in flap deflection, in log(Re) and in alpha. Flap and Re outside
        the table are clamped to its range (a dimension of size 1 is constant), and so is alpha:
        the lifting line is meant to stay inside the polar's alpha range (post-stall models come
        in Ch. 3, (3.10)–(3.15)), so an angle beyond the table returns the value at the nearest end.
        Fully vectorised.
        """
        if np.ndim(flap_deg) != 0:
            raise ValueError("PolarTable.curves: flap_deg must be a scalar; use evaluate() for per-point flaps")
        re_arr = np.atleast_1d(np.asarray(reynolds, dtype=float)).reshape(-1, 1)
        a_arr = np.atleast_1d(np.asarray(alpha_deg, dtype=float)).reshape(1, -1)
        cl, cd, cm = self._interp(np.float64(flap_deg), re_arr, a_arr)
        return cl, cd, cm

    def evaluate(self, flap_deg: Any, reynolds: Any, alpha_deg: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``cl, cd, cm`` at the points given by broadcasting the three arguments (same rules as :meth:`curves`)."""
        cl, cd, cm = self._interp(flap_deg, reynolds, alpha_deg)
        return cl, cd, cm

    def reference_reynolds(self) -> float:
        """Geometric mean of the table's Re range (the single Re, possibly NaN, if there is one)."""
        return (
            float(math.sqrt(self.reynolds[0] * self.reynolds[-1]))
            if self.reynolds.size > 1
            else float(self.reynolds[0])
        )

    def linear_fit(
        self,
        alpha_range_deg: tuple[float, float] = (-2.0, 6.0),
        flap_deg: float = 0.0,
        reynolds: Any = None,
    ) -> tuple[Any, Any]:
        """Least-squares line cl = a (alpha - alpha_0L) over ``alpha_range_deg``: ``(a per rad, alpha_0L deg)``.

        Fitted to the table's alpha points inside the range (and the range's ends, interpolated).
        ``reynolds`` defaults to :meth:`reference_reynolds`; an array gives arrays. The range must
        lie inside the table's alpha range.
        """
        lo, hi = (float(v) for v in alpha_range_deg)
        if not lo < hi:
            raise ValueError(f"linear_fit: alpha range {alpha_range_deg} is empty")
        if lo < self.alpha_deg[0] or hi > self.alpha_deg[-1]:
            raise ValueError(
                f"linear_fit: alpha range {alpha_range_deg} leaves the table's range "
                f"[{self.alpha_deg[0]:g}, {self.alpha_deg[-1]:g}] deg"
            )
        re_in = self.reference_reynolds() if reynolds is None else reynolds
        scalar = np.ndim(re_in) == 0
        inside = self.alpha_deg[(self.alpha_deg > lo) & (self.alpha_deg < hi)]
        pts = np.concatenate([[lo], inside, [hi]])
        cl = self.curves(flap_deg, np.atleast_1d(re_in), pts)[0]  # (ns, np)
        x = np.deg2rad(pts)
        xm = x.mean()
        ym = cl.mean(axis=1)
        slope = ((x - xm) * (cl - ym[:, None])).sum(axis=1) / ((x - xm) ** 2).sum()
        with np.errstate(divide="ignore", invalid="ignore"):
            alpha0 = np.rad2deg(xm - ym / slope)
        if scalar:
            return float(slope[0]), float(alpha0[0])
        return slope, alpha0

    def cl_max(self, flap_deg: float = 0.0, reynolds: Any = None, *, window_deg: float = 2.0) -> tuple[float, float]:
        """Stall: the first lift peak at positive alpha, ``(cl_max, alpha_deg)``, on the table's alpha grid.

        The peak is the first local maximum at alpha >= 0 that is also the largest cl within
        ``window_deg`` on either side (so small wiggles of the attached range do not count, and
        the unreliable deep-stall rise that NeuralFoil shows beyond the first peak is not taken
        for cl_max). Without such a peak (no stall inside the table) the largest cl at
        alpha >= 0 is returned, which then lies at the table's last angle.
        """
        re_in = self.reference_reynolds() if reynolds is None else float(reynolds)
        cl = self.curves(flap_deg, [re_in], self.alpha_deg)[0][0]
        a = self.alpha_deg
        start = int(np.searchsorted(a, 0.0)) if a[-1] >= 0 else 0
        for i in range(max(start, 1), a.size - 1):
            if cl[i] >= cl[i - 1] and cl[i] > cl[i + 1]:
                near = np.abs(a - a[i]) <= window_deg
                if cl[i] >= cl[near].max():
                    return float(cl[i]), float(a[i])
        i = start + int(np.argmax(cl[start:]))
        return float(cl[i]), float(a[i])


def flap_effectiveness_thin_airfoil(hinge_x_over_c: float) -> float:
    """Thin-airfoil flap lift effectiveness dcl/d(delta) per radian, hinge at ``x/c``.

    Glauert: cos(theta_h) = 1 - 2 x_h/c, dcl/d(delta) = 2 (pi - theta_h + sin theta_h)
    = 2 pi tau with tau = 1 - (theta_h - sin theta_h)/pi (3.83/rad for a hinge at 75 % chord).
    """
    if not 0.0 < hinge_x_over_c < 1.0:
        raise ValueError(f"hinge_x_over_c must be in (0, 1), got {hinge_x_over_c}")
    theta = math.acos(1.0 - 2.0 * hinge_x_over_c)
    return 2.0 * (math.pi - theta + math.sin(theta))


def alpha_grid(spec: Mapping[str, Any]) -> np.ndarray:
    """Angles ``start, start + step, ..., stop`` (deg) of ``polar_grid.alpha_deg``.

    ``stop - start`` must be a positive whole multiple of ``step`` (to 1e-9 of a step), see
    :func:`perchpipe.aero.polar_names.check_alpha_grid`.
    """
    start, step, count = check_alpha_grid(spec)
    return start + step * np.arange(count)
