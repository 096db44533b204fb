"""Airfoil section polars: cl, cd, cm over angle of attack, flap deflection and Reynolds number.

Spec §3.2. Two sources, chosen per airfoil in the config (``airfoils.<key>.source``):

* ``neuralfoil``: :func:`neuralfoil_polar` computes the polar from the airfoil's coordinates with
  NeuralFoil (weights ship in the wheel; no network) over the configured grid
  (``polar_grid``). Coordinates come from the UIUC database that AeroSandbox ships (by name, e.g.
  ``"sd7062"``; NACA 4-digit names such as ``"naca0009"`` are generated) or from a ``.dat`` file
  (Selig or Lednicer format). Flap deflections are trailing-edge control surfaces
  (``asb.Airfoil.add_control_surface``), positive trailing edge down (raises cl).
* ``file``: :func:`read_polar_file` ingests an XFOIL polar (``.pol``/``.txt``) or a CSV with
  columns ``alpha_deg, cl, cd, cm`` (optional ``flap_deg``, ``Re``, ``confidence``). A malformed
  file raises :class:`PolarFileError` with the message ``"<file>:<line>: <reason>"``.

Both give a :class:`PolarTable`: the coefficients on a full (flap, Re, alpha) grid, with linear
interpolation (:meth:`PolarTable.curves`, :meth:`PolarTable.evaluate`) and a small-angle linear fit
(:meth:`PolarTable.linear_fit`). Entry point of the ``airfoil_polars`` rule: :func:`run`, which
writes ``results/polars/{airfoil}.parquet`` in long form
(``alpha_deg, flap_deg, Re, cl, cd, cm, confidence``).

Conventions: angles in degrees, coefficients about the quarter chord (cm positive nose up), Re
based on the chord. ``confidence`` is NeuralFoil's ``analysis_confidence`` (0..1); NaN where it is
not estimated (user polar files without a ``confidence`` column). A table with a single Reynolds
number may carry ``Re = NaN`` (a file that states none): it is then Reynolds-independent.
"""

from __future__ import annotations

import codecs
import csv
import dataclasses
import hashlib
import logging
import math
import re
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.tools.io import configure_job_log, write_parquet

__all__ = [
    "COLUMNS",
    "CoordinateFileError",
    "PolarFileError",
    "PolarTable",
    "alpha_grid",
    "flap_effectiveness_thin_airfoil",
    "is_coordinate_path",
    "load_airfoil",
    "neuralfoil_polar",
    "read_coordinates",
    "read_polar_file",
    "run",
]

log = logging.getLogger("perchpipe.aero.polars")

#: Columns of the long-form polar frame (and of ``results/polars/{airfoil}.parquet``).
COLUMNS = ("alpha_deg", "flap_deg", "Re", "cl", "cd", "cm", "confidence")

#: Schema version of the polar artifact.
SCHEMA_VERSION = 1

PathLike = str | Path


# --------------------------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------------------------


class _FileFormatError(ValueError):
    """A malformed input file: the message is ``"<file>:<line>: <reason>"``."""

    def __init__(self, path: PathLike, line: int, reason: str) -> None:
        self.path = str(path)
        self.line = int(line)
        self.reason = reason
        super().__init__(f"{self.path}:{self.line}: {reason}")


class PolarFileError(_FileFormatError):
    """A polar file (XFOIL or CSV) that cannot be read: ``"<file>:<line>: <reason>"``."""


class CoordinateFileError(_FileFormatError):
    """An airfoil coordinate file (``.dat``) that cannot be read: ``"<file>:<line>: <reason>"``."""


def _read_text(path: Path, error: type[_FileFormatError], what: str) -> str:
    """The text of a UTF-8 input file: a byte-order mark dropped, CRLF and CR line ends read as LF.

    Bytes that are not UTF-8 raise ``error`` at their line (a silent replacement character
    would surface later as a confusing "non-numeric value" or "missing column").
    """
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: {what} not found") from None
    if data.startswith(b"PAR1"):
        raise error(
            path,
            1,
            f"a Parquet file, not a {what} (XFOIL polar output or CSV text); a polar artifact "
            "of results/polars/ is an output, not an input",
        )
    data = data.removeprefix(codecs.BOM_UTF8)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line_start = data.rfind(b"\n", 0, exc.start) + 1
        raise error(
            path,
            data.count(b"\n", 0, exc.start) + 1,
            f"not UTF-8 text: byte 0x{data[exc.start]:02x} at column {exc.start - line_start + 1} "
            "(save the file as UTF-8)",
        ) from None
    return text.replace("\r\n", "\n").replace("\r", "\n")


# --------------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------------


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
        """``cl, cd, cm`` at one flap deflection, each ``(ns, na_out)`` for ``reynolds (ns,)`` x ``alpha_deg (na_out,)``.

        Linear interpolation in flap deflection, in log(Re) and in alpha. Flap and Re outside
        the table are clamped to its range (a dimension of size 1 is constant), and so is alpha:
        the lifting line is meant to stay inside the polar's alpha range (post-stall models come
        later, spec §3.6), so an angle beyond the table returns the value at the nearest end.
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


# --------------------------------------------------------------------------------------------
# grids
# --------------------------------------------------------------------------------------------


def alpha_grid(spec: Mapping[str, Any]) -> np.ndarray:
    """Angles ``start, start + step, ..., stop`` (deg) of ``polar_grid.alpha_deg``.

    ``stop - start`` must be a positive whole multiple of ``step`` (to 1e-9 of a step).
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
    return start + step * np.arange(int(round(n)) + 1)


def _increasing(values: Iterable[float], name: str) -> np.ndarray:
    arr = np.asarray(list(values) if not isinstance(values, np.ndarray) else values, dtype=float).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)) or (arr.size > 1 and not np.all(np.diff(arr) > 0)):
        raise ValueError(f"{name} must be a non-empty, strictly increasing list of numbers, got {arr.tolist()}")
    return arr


# --------------------------------------------------------------------------------------------
# coordinates
# --------------------------------------------------------------------------------------------


def is_coordinate_path(name: str) -> bool:
    """Whether an airfoil ``name`` is a coordinate file path (ends in .dat or has a directory) rather than a database name."""
    return name.lower().endswith(".dat") or Path(name).name != name


def read_coordinates(path: PathLike) -> tuple[str, np.ndarray]:
    """Read a ``.dat`` airfoil file: ``(name, coordinates (n, 2))`` in Selig order.

    Selig: a name line, then ``x y`` from the trailing edge over the upper surface to the leading
    edge and back over the lower surface. Lednicer: a name line, a line with the point counts of
    the upper and lower surfaces (e.g. ``61. 61.``), then both surfaces from the leading edge to
    the trailing edge (blank lines between them). A malformed file raises
    :class:`CoordinateFileError` naming the file and line.
    """
    path = Path(path)
    text = _read_text(path, CoordinateFileError, "airfoil coordinate file")
    rows: list[tuple[int, float, float]] = []
    name = path.stem
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = line.replace(",", " ").split()
        try:
            values = [float(v) for v in fields]
        except ValueError:
            values = None
        if values is None or len(values) != 2:
            if not rows and lineno == _first_content_line(text):
                name = line  # the name line
                continue
            raise CoordinateFileError(path, lineno, f"expected two numbers 'x y', got {line!r}")
        if not all(math.isfinite(v) for v in values):
            raise CoordinateFileError(path, lineno, f"non-finite coordinate in {line!r}")
        rows.append((lineno, values[0], values[1]))
    if not rows:
        raise CoordinateFileError(path, 1, "no coordinates in the file")
    first_line, c0, c1 = rows[0]
    if c0 > 1.5 and c1 > 1.5:  # Lednicer: point counts
        if c0 != int(c0) or c1 != int(c1):
            raise CoordinateFileError(
                path, first_line, f"Lednicer point counts must be whole numbers, got {c0:g}, {c1:g}"
            )
        n_up, n_lo = int(c0), int(c1)
        pts = rows[1:]
        if len(pts) != n_up + n_lo:
            where = pts[-1][0] if pts else first_line
            raise CoordinateFileError(
                path,
                where,
                f"Lednicer header (line {first_line}) announces {n_up} + {n_lo} points, the file has {len(pts)}",
            )
        upper = np.array([(x, y) for _, x, y in pts[:n_up]])
        lower = np.array([(x, y) for _, x, y in pts[n_up:]])
        if np.allclose(upper[0], lower[0]):
            lower = lower[1:]
        coords = np.concatenate([upper[::-1], lower])
    else:
        coords = np.array([(x, y) for _, x, y in rows])
    if len(coords) < 6:
        raise CoordinateFileError(path, rows[-1][0], f"only {len(coords)} points: too few for an airfoil")
    return name, coords


def _first_content_line(text: str) -> int:
    for lineno, raw in enumerate(text.splitlines(), start=1):
        if raw.strip() and not raw.strip().startswith("#"):
            return lineno
    return 1


def load_airfoil(name: str) -> tuple[Any, str]:
    """``(aerosandbox.Airfoil, description)`` for a UIUC/NACA name or a ``.dat`` file path."""
    import aerosandbox as asb

    if is_coordinate_path(name):
        title, coords = read_coordinates(name)
        digest = hashlib.sha256(Path(name).read_bytes()).hexdigest()[:16]
        return asb.Airfoil(name=title, coordinates=coords), f"file {name} ({title}; sha256 {digest})"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        airfoil = asb.Airfoil(name)
    if airfoil.coordinates is None:
        raise ValueError(
            f"airfoil {name!r}: not in the UIUC airfoil database shipped with aerosandbox "
            f"{asb.__version__} and not a NACA 4-digit name; give a name from "
            f"aerosandbox/geometry/airfoil/airfoil_database (without .dat) or a path to a .dat file"
        )
    return airfoil, f"aerosandbox {asb.__version__} airfoil {name!r} ({len(airfoil.coordinates)} points)"


# --------------------------------------------------------------------------------------------
# NeuralFoil
# --------------------------------------------------------------------------------------------


def neuralfoil_polar(
    airfoil: str,
    *,
    alpha_deg: Sequence[float] | np.ndarray,
    flap_deg: Sequence[float] | np.ndarray,
    reynolds: Sequence[float] | np.ndarray,
    hinge_x_over_c: float = 0.75,
    model_size: str = "large",
    n_crit: float = 9.0,
) -> PolarTable:
    """NeuralFoil polar of ``airfoil`` (UIUC/NACA name or ``.dat`` path) on the given grid.

    Each flap deflection (deg, positive trailing edge down) is a trailing-edge control surface
    hinged at ``hinge_x_over_c`` (``asb.Airfoil.add_control_surface``, applied for 0° too so
    every flap has the same paneling); alpha is measured from the undeflected chord line. One
    NeuralFoil call per flap value, vectorised over the (Re, alpha) grid; its
    ``analysis_confidence`` is kept as ``confidence``. Free transition (``n_crit``).
    """
    import neuralfoil as nf

    alpha = _increasing(alpha_deg, "alpha_deg")
    flaps = _increasing(flap_deg, "flap_deg")
    res = _increasing(reynolds, "reynolds")
    if not np.all(res > 0):
        raise ValueError(f"reynolds must be positive, got {res.tolist()}")
    if not 0.0 < float(hinge_x_over_c) < 1.0:
        raise ValueError(f"hinge_x_over_c must be in (0, 1), got {hinge_x_over_c}")
    base, description = load_airfoil(airfoil)
    re_grid, a_grid = np.meshgrid(res, alpha, indexing="ij")  # (nr, na)
    shape = (flaps.size, res.size, alpha.size)
    out = {k: np.empty(shape) for k in ("CL", "CD", "CM", "analysis_confidence")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for i, delta in enumerate(flaps):
            deflected = base.add_control_surface(deflection=float(delta), hinge_point_x=float(hinge_x_over_c))
            aero = nf.get_aero_from_airfoil(
                deflected,
                alpha=a_grid.ravel(),
                Re=re_grid.ravel(),
                n_crit=float(n_crit),
                model_size=model_size,
            )
            for key in out:
                out[key][i] = np.asarray(aero[key], dtype=float).reshape(re_grid.shape)
    source = (
        f"neuralfoil {_version('neuralfoil')} (model_size {model_size}, n_crit {float(n_crit):g}, "
        f"hinge x/c {float(hinge_x_over_c):g}) on {description}"
    )
    return PolarTable(
        name=Path(airfoil).stem if is_coordinate_path(airfoil) else airfoil,
        alpha_deg=alpha,
        flap_deg=flaps,
        reynolds=res,
        cl=out["CL"],
        cd=out["CD"],
        cm=out["CM"],
        confidence=out["analysis_confidence"],
        source=source,
    )


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "unknown"


# --------------------------------------------------------------------------------------------
# polar files
# --------------------------------------------------------------------------------------------

_XFOIL_RE = re.compile(r"\bRe\s*=\s*([-+]?\d+(?:\.\d*)?|[-+]?\.\d+)\s*e\s*([-+]?\d+)", re.IGNORECASE)
_XFOIL_NCRIT = re.compile(r"\bNcrit\s*=\s*([-+]?\d+(?:\.\d*)?)", re.IGNORECASE)
_XFOIL_NAME = re.compile(r"Calculated polar for:\s*(.*\S)", re.IGNORECASE)


def read_polar_file(path: PathLike, *, reynolds: float | None = None) -> PolarTable:
    """Read a user polar: XFOIL polar output or CSV. Returns a :class:`PolarTable`.

    * XFOIL (``.pol``, ``.txt``, or any file with an XFOIL header): ``Re = 1.000 e 6`` in the
      header, the table ``alpha CL CD CDp CM ...`` after the dashed line; one Re, no flap
      (nf = nr = 1, flap 0°).
    * CSV (``.csv``): header ``alpha_deg, cl, cd, cm`` plus optional ``flap_deg``, ``Re``,
      ``confidence`` (other columns are ignored, ``#`` lines are comments). The (flap, Re)
      blocks must form a full grid with the same alpha values, alpha increasing in file order
      within each block. Without an ``Re`` column the table has one Re: ``reynolds`` if given,
      else NaN (Reynolds-independent).

    Every data row must have the header's field count. XFOIL writes fixed-width columns (right
    aligned under the dashed line): when the first row keeps that layout every row must, so a
    row cut inside a field or edited out of alignment is caught. A file whose last line has no
    final newline may be cut inside its last field: if that field has fewer decimals than the
    same column on the rows above, the file is rejected as truncated (end it with a newline if the
    value is complete). The file must be UTF-8 (a byte-order mark is dropped; CRLF is fine).

    A malformed file raises :class:`PolarFileError` (``"<file>:<line>: <reason>"``): missing
    column, wrong field count, misaligned or truncated row, non-numeric value, NaN or infinity,
    non-monotonic alpha within a block, incomplete grid, empty file, non-UTF-8 bytes, unknown
    format.
    """
    path = Path(path)
    text = _read_text(path, PolarFileError, "polar file")
    lines = text.split("\n")
    if not any(line.strip() for line in lines):
        raise PolarFileError(path, 1, "empty file: no polar data")
    # a row cut inside a field can only be the file's last line, and only if no newline ends it
    cut = len(lines) if lines[-1].strip() else 0
    suffix = path.suffix.lower()
    looks_xfoil = any(_xfoil_header(line) for line in lines)
    if suffix == ".csv":
        return _read_csv(path, lines, reynolds, cut)
    if suffix in (".pol", ".txt") or looks_xfoil:
        return _read_xfoil(path, lines, cut)
    first = next(i for i, line in enumerate(lines, start=1) if line.strip())
    if "alpha_deg" in lines[first - 1] and "," in lines[first - 1]:
        return _read_csv(path, lines, reynolds, cut)
    raise PolarFileError(
        path,
        first,
        f"unknown polar format (suffix {path.suffix or 'none'!r}): expected an XFOIL polar "
        "(.pol/.txt, header with 'Re = ... e 6' and an 'alpha CL CD ... CM' table) or a CSV with "
        "columns alpha_deg, cl, cd, cm",
    )


def _xfoil_header(line: str) -> bool:
    tokens = line.split()
    return bool(tokens) and tokens[0].lower() == "alpha" and "cl" in (t.lower() for t in tokens)


def _number(path: Path, lineno: int, token: str, column: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise PolarFileError(path, lineno, f"non-numeric value {token!r} in column {column}") from None
    if math.isnan(value):
        raise PolarFileError(path, lineno, f"NaN in column {column}")
    if not math.isfinite(value):
        raise PolarFileError(path, lineno, f"non-finite value {token!r} in column {column}")
    return value


def _decimals(token: str) -> int:
    """Digits after the decimal point of a number as written (``"-0.0541"`` → 4, ``"1e-3"`` → 0)."""
    mantissa = re.split("[eE]", token, maxsplit=1)[0]
    return len(mantissa.partition(".")[2])


def _check_cut(path: Path, lineno: int, token: str, column: str, above: Sequence[str]) -> None:
    """Reject the file's unterminated last line if its last field looks cut: fewer decimals than every row above."""
    try:
        if not above or not all(math.isfinite(float(t)) for t in above):
            return
    except ValueError:
        return  # not a numeric column: no precision to compare
    digits = {_decimals(t) for t in above}
    if len(digits) == 1 and (not token or _decimals(token) < (want := digits.pop())):
        found = (
            "is empty" if not token else f"{token!r} has {_decimals(token)} decimals where the rows above have {want}"
        )
        raise PolarFileError(
            path,
            lineno,
            f"truncated file: the last line has no final newline and its last field (column {column}) {found}: "
            "the row was cut inside that field (if the value is complete, end the file with a newline)",
        )


def _right_edges(line: str) -> list[int]:
    return [m.end() for m in re.finditer(r"\S+", line)]


def _read_xfoil(path: Path, lines: list[str], cut: int = 0) -> PolarTable:
    """An XFOIL polar; ``cut``: the line number of an unterminated last line (0: the file ends with a newline)."""
    header = next((i for i, line in enumerate(lines, start=1) if _xfoil_header(line)), None)
    if header is None:
        first = next(i for i, line in enumerate(lines, start=1) if line.strip())
        raise PolarFileError(path, first, "not an XFOIL polar: no 'alpha CL CD CDp CM ...' table header")
    head_text = "\n".join(lines[: header - 1])
    m = _XFOIL_RE.search(head_text)
    if m is None:
        raise PolarFileError(path, header, "missing 'Re = <mantissa> e <exponent>' in the header above the table")
    re_value = float(m.group(1)) * 10.0 ** int(m.group(2))
    if not re_value > 0:
        raise PolarFileError(
            path,
            head_text[: m.start()].count("\n") + 1,
            f"Re = {re_value:g}: an inviscid polar has no drag; give a viscous polar",
        )
    names = lines[header - 1].split()
    tokens = [t.lower() for t in names]
    cols = {}
    for want, label in (("alpha", "alpha"), ("cl", "CL"), ("cd", "CD"), ("cm", "CM")):
        if want not in tokens:
            raise PolarFileError(path, header, f"missing column {label} in the table header")
        cols[want] = tokens.index(want)
    dashed = lines[header] if header < len(lines) else ""
    if not set(dashed.strip()) <= {"-", " "} or not dashed.strip():
        raise PolarFileError(path, header + 1, "expected the dashed line '------- --------' under the table header")
    # The dashed line draws one rule per column, right-aligned with XFOIL's fixed-width fields; it
    # sets the field count (a header name may hold a space, e.g. XFLR5's "Top Xtr").
    rules = _right_edges(dashed)
    n_fields = len(rules)
    if n_fields <= max(cols.values()):
        raise PolarFileError(
            path,
            header + 1,
            f"the dashed line rules {n_fields} columns, but the header names {len(names)} ({' '.join(names)})",
        )
    labels = names if len(names) == n_fields else [f"{i + 1}" for i in range(n_fields)]
    data_lines = [i for i in range(header + 2, len(lines) + 1) if lines[i - 1].strip()]
    # fixed width: the first row's fields end where the rules do, all shifted alike if at all (older
    # files draw the rules one character left of the fields)
    layout = _right_edges(lines[data_lines[0] - 1]) if data_lines else []
    if "\t" in dashed or len(layout) != n_fields or len({e - r for e, r in zip(layout, rules)}) != 1:
        layout = []  # free format: no column positions to check
    alphas: list[float] = []
    data: dict[str, list[float]] = {"cl": [], "cd": [], "cm": []}
    last_fields: list[str] = []
    last_line = header + 1
    for lineno in data_lines:
        raw = lines[lineno - 1]
        line = raw.strip()
        fields = line.split()
        final = lineno == cut
        if len(fields) != n_fields:
            raise PolarFileError(
                path,
                lineno,
                f"expected {n_fields} fields ({' '.join(labels)}) as in the table header, got {len(fields)}: {line!r}"
                + (" (the file ends inside this row: it is truncated)" if final else ""),
            )
        if layout and (edges := _right_edges(raw)) != layout:
            k = next(i for i, (e, want) in enumerate(zip(edges, layout)) if e != want)
            why = (
                "the file ends inside this field: it is truncated"
                if final and k == n_fields - 1
                else "XFOIL writes fixed-width columns: the row is cut short or edited out of alignment"
            )
            raise PolarFileError(
                path,
                lineno,
                f"field {labels[k]} ({fields[k]!r}) ends at character {edges[k]}, but the table's column ends at "
                f"character {layout[k]} (as on line {data_lines[0]}): {why}",
            )
        if final:
            _check_cut(path, lineno, fields[-1], labels[-1], last_fields)
        last_fields.append(fields[-1])
        alpha = _number(path, lineno, fields[cols["alpha"]], "alpha")
        if alphas and not alpha > alphas[-1]:
            raise PolarFileError(
                path,
                lineno,
                f"alpha {alpha:g} does not increase (previous {alphas[-1]:g}): alpha must be strictly increasing",
            )
        alphas.append(alpha)
        for key, label in (("cl", "CL"), ("cd", "CD"), ("cm", "CM")):
            data[key].append(_number(path, lineno, fields[cols[key]], label))
        last_line = lineno
    if len(alphas) < 2:
        raise PolarFileError(
            path, last_line, f"{len(alphas)} data row(s) after the table header: need at least two angles"
        )
    bad = [i for i, v in enumerate(data["cd"]) if v < 0]
    if bad:
        raise PolarFileError(path, data_lines[bad[0]], f"negative drag coefficient CD = {data['cd'][bad[0]]:g}")
    name_m = _XFOIL_NAME.search(head_text)
    name = name_m.group(1) if name_m else path.stem
    ncrit = _XFOIL_NCRIT.search(head_text)
    shape = (1, 1, len(alphas))
    return PolarTable(
        name=name,
        alpha_deg=np.array(alphas),
        flap_deg=np.array([0.0]),
        reynolds=np.array([re_value]),
        cl=np.reshape(data["cl"], shape),
        cd=np.reshape(data["cd"], shape),
        cm=np.reshape(data["cm"], shape),
        source=f"XFOIL polar file {path} (Re {re_value:.4g}" + (f", Ncrit {ncrit.group(1)}" if ncrit else "") + ")",
    )


_CSV_REQUIRED = ("alpha_deg", "cl", "cd", "cm")
_CSV_OPTIONAL = ("flap_deg", "re", "confidence")


def _read_csv(path: Path, lines: list[str], reynolds: float | None, cut: int = 0) -> PolarTable:
    """A CSV polar; ``cut`` as for :func:`_read_xfoil`."""
    numbered = [
        (i, line) for i, line in enumerate(lines, start=1) if line.strip() and not line.lstrip().startswith("#")
    ]
    if not numbered:
        raise PolarFileError(path, 1, "empty file: only comments, no header or data")
    header_line, header_text = numbered[0]
    header = [h.strip() for h in next(csv.reader([header_text]))]
    lower = [h.lower() for h in header]
    missing = [c for c in _CSV_REQUIRED if c not in lower]
    if missing:
        tabs = " (the header is tab-separated: a CSV polar must be comma-separated)" if "\t" in header_text else ""
        raise PolarFileError(
            path,
            header_line,
            f"missing column(s) {', '.join(missing)} in the header (found {', '.join(header)}; "
            f"required {', '.join(_CSV_REQUIRED)}, optional flap_deg, Re, confidence){tabs}",
        )
    dup = sorted({h for h in lower if lower.count(h) > 1 and h in _CSV_REQUIRED + _CSV_OPTIONAL})
    if dup:
        raise PolarFileError(path, header_line, f"duplicate column(s) {', '.join(dup)} in the header")
    idx = {c: lower.index(c) for c in _CSV_REQUIRED + _CSV_OPTIONAL if c in lower}

    def bname(key: tuple[float, float]) -> str:
        return _block_name(key, has_flap="flap_deg" in idx, has_re="re" in idx)

    ignored = [h or f"(unnamed column {i + 1})" for i, h in enumerate(header) if h.lower() not in idx]
    if ignored:
        log.warning("%s: ignoring column(s) %s", path, ", ".join(ignored))
    if len(numbered) < 2:
        raise PolarFileError(path, header_line, "no data rows after the header")
    if reynolds is not None and not float(reynolds) > 0:
        raise ValueError(f"read_polar_file({path}): reynolds must be positive, got {reynolds}")
    default_re = float(reynolds) if reynolds is not None else math.nan
    blocks: dict[tuple[float, float], dict[str, Any]] = {}
    last_fields: list[str] = []
    for lineno, text in numbered[1:]:
        fields = [f.strip() for f in next(csv.reader([text]))]
        final = lineno == cut
        if len(fields) != len(header):
            hint = (
                " (a trailing comma?)"
                if len(fields) > len(header) and not any(fields[len(header) :])
                else " (the file ends inside this row: it is truncated)"
                if final
                else ""
            )
            raise PolarFileError(
                path, lineno, f"expected {len(header)} fields (as in the header), got {len(fields)}{hint}"
            )
        if final:
            _check_cut(path, lineno, fields[-1], header[-1], last_fields)
        last_fields.append(fields[-1])
        row = {c: _number(path, lineno, fields[i], header[i]) for c, i in idx.items()}
        if row["cd"] < 0:
            raise PolarFileError(path, lineno, f"negative drag coefficient cd = {row['cd']:g}")
        if "re" in row and not row["re"] > 0:
            raise PolarFileError(path, lineno, f"Re must be positive, got {row['re']:g}")
        if "confidence" in row and not 0.0 <= row["confidence"] <= 1.0:
            raise PolarFileError(path, lineno, f"confidence must be in [0, 1], got {row['confidence']:g}")
        key = (row.get("flap_deg", 0.0), row.get("re", 0.0))  # 0.0: no Re column (placeholder)
        block = blocks.setdefault(key, {"line": lineno, "alpha": [], "cl": [], "cd": [], "cm": [], "confidence": []})
        if block["alpha"] and not row["alpha_deg"] > block["alpha"][-1]:
            raise PolarFileError(
                path,
                lineno,
                f"alpha_deg {row['alpha_deg']:g} does not increase within the block {bname(key)} "
                f"(previous {block['alpha'][-1]:g}): alpha must be strictly increasing in each block",
            )
        block["alpha"].append(row["alpha_deg"])
        for c in ("cl", "cd", "cm"):
            block[c].append(row[c])
        block["confidence"].append(row.get("confidence", math.nan))
    flaps = sorted({k[0] for k in blocks})
    res = sorted({k[1] for k in blocks})
    for f in flaps:
        for r in res:
            if (f, r) not in blocks:
                raise PolarFileError(
                    path,
                    header_line,
                    f"incomplete grid: no rows for {bname((f, r))} (every flap_deg x Re "
                    f"combination must be present; flap_deg {flaps}, Re {res})",
                )
    ref_key, ref = next(iter(blocks.items()))
    for key, block in blocks.items():
        if block["alpha"] != ref["alpha"]:
            raise PolarFileError(
                path,
                block["line"],
                f"incomplete grid: block {bname(key)} has alpha_deg {_short(block['alpha'])}, "
                f"block {bname(ref_key)} (line {ref['line']}) has {_short(ref['alpha'])}; "
                "every block must have the same angles",
            )
    if len(ref["alpha"]) < 2:
        raise PolarFileError(path, ref["line"], "each block needs at least two angles")
    shape = (len(flaps), len(res), len(ref["alpha"]))

    def grid(c: str) -> np.ndarray:
        return np.array([[blocks[(f, r)][c] for r in res] for f in flaps], dtype=float).reshape(shape)

    conf = grid("confidence") if "confidence" in idx else None
    reynolds_out = np.array(res) if "re" in idx else np.array([default_re])
    return PolarTable(
        name=path.stem,
        alpha_deg=np.array(ref["alpha"]),
        flap_deg=np.array(flaps),
        reynolds=reynolds_out,
        cl=grid("cl"),
        cd=grid("cd"),
        cm=grid("cm"),
        confidence=conf,
        source=f"CSV polar file {path}",
    )


def _block_name(key: tuple[float, float], *, has_flap: bool = True, has_re: bool = True) -> str:
    parts = ([f"flap_deg={key[0]:g}"] if has_flap else []) + ([f"Re={key[1]:g}"] if has_re else [])
    return "(" + ", ".join(parts) + ")" if parts else "(the only block)"


def _short(values: list[float]) -> str:
    if len(values) <= 6:
        return "[" + ", ".join(f"{v:g}" for v in values) + "]"
    return f"[{values[0]:g}, {values[1]:g}, ..., {values[-1]:g}] ({len(values)} values)"


# --------------------------------------------------------------------------------------------
# rule entry point
# --------------------------------------------------------------------------------------------


def build_table(entry: Mapping[str, Any], grid: Mapping[str, Any] | None) -> tuple[PolarTable, dict[str, Any]]:
    """Polar of one ``airfoils.<key>`` config entry (``grid`` = ``polar_grid``, for NeuralFoil): ``(table, settings)``."""
    source = entry["source"]
    if source == "neuralfoil":
        if grid is None:
            raise ValueError("a neuralfoil polar needs the polar_grid config")
        table = neuralfoil_polar(
            str(entry["name"]),
            alpha_deg=alpha_grid(grid["alpha_deg"]),
            flap_deg=grid["flap_deg"],
            reynolds=grid["reynolds"],
            hinge_x_over_c=float(entry.get("hinge_x_over_c", 0.75)),
            model_size=str(grid["model_size"]),
            n_crit=float(grid["n_crit"]),
        )
        settings = {
            "source": "neuralfoil",
            "airfoil_name": str(entry["name"]),
            "hinge_x_over_c": float(entry.get("hinge_x_over_c", 0.75)),
            "model_size": str(grid["model_size"]),
            "n_crit": float(grid["n_crit"]),
            "neuralfoil_version": _version("neuralfoil"),
            "aerosandbox_version": _version("aerosandbox"),
            "flap_convention": "positive trailing edge down; asb.Airfoil.add_control_surface",
            "description": table.source,
        }
        return table, settings
    if source == "file":
        path = Path(str(entry["path"]))
        table = read_polar_file(path, reynolds=entry.get("reynolds"))
        settings = {
            "source": "file",
            "path": str(path),
            "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
            "description": table.source,
        }
        if "name" in entry:
            settings["airfoil_name"] = str(entry["name"])
        return table, settings
    raise ValueError(f"unknown polar source {source!r}; expected 'neuralfoil' or 'file'")


def summary(table: PolarTable) -> pd.DataFrame:
    """cl_max, its alpha, lift slope and zero-lift angle at each Re, flap nearest 0°."""
    flap = float(table.flap_deg[np.argmin(np.abs(table.flap_deg))])
    rows = []
    lo, hi = max(-2.0, table.alpha_deg[0]), min(6.0, table.alpha_deg[-1])
    for r in table.reynolds:
        clmax, a_clmax = table.cl_max(flap, r)
        slope, a0 = table.linear_fit((lo, hi), flap, r) if lo < hi else (math.nan, math.nan)
        rows.append(
            {
                "flap_deg": flap,
                "Re": r,
                "cl_max": clmax,
                "alpha_cl_max_deg": a_clmax,
                "lift_slope_per_rad": slope,
                "alpha_zero_lift_deg": a0,
            }
        )
    return pd.DataFrame(rows)


def run(*, airfoil: str, cfg: Mapping[str, Any], output: str, log: str | None = None) -> PolarTable:
    """Rule ``airfoil_polars``: build the polar of ``airfoil`` from its config slice, write ``output``.

    ``cfg`` = ``{"airfoil": <airfoils.<key> entry>, "polar_grid": <polar_grid>}`` (the grid only
    for ``source: neuralfoil``). Writes the long form (:data:`COLUMNS`) with the source and its
    settings in the metadata ``extra`` and logs a summary (cl_max, its alpha, lift slope, alpha_0L).
    """
    configure_job_log(log)
    logger = logging.getLogger("perchpipe.aero.polars")
    try:
        table, settings = build_table(cfg["airfoil"], cfg.get("polar_grid"))
    except Exception as exc:  # the reason belongs in the job's log too, not only on stderr
        logger.error("airfoil %s: %s", airfoil, exc)
        raise
    df = table.to_frame()
    summ = summary(table)
    nf_, nr_, na_ = table.shape
    extra: dict[str, Any] = {
        **settings,
        "airfoil": airfoil,
        "name": table.name,
        "grid": {"n_flap": nf_, "n_Re": nr_, "n_alpha": na_},
        "units": "alpha_deg, flap_deg in degrees (flap positive trailing edge down); Re on the chord; "
        "cl, cd, cm about the quarter chord, cm positive nose up; confidence 0..1 (NaN: not estimated)",
        "alpha_extrapolation": "none: PolarTable.curves clamps alpha to the table's range",
        "summary": [
            {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()}
            for row in summ.to_dict(orient="records")
        ],
    }
    write_parquet(df, output, artifact="polars/airfoil", config_slice=cfg, schema_version=SCHEMA_VERSION, extra=extra)
    logger.info("airfoil %s: %s", airfoil, table.source)
    logger.info("grid: %d flap x %d Re x %d alpha (%g..%g deg)", nf_, nr_, na_, table.alpha_deg[0], table.alpha_deg[-1])
    with pd.option_context("display.width", 140, "display.max_columns", 20):
        logger.info(
            "summary at flap %g deg:\n%s", summ["flap_deg"].iloc[0], summ.to_string(index=False, float_format="%.4g")
        )
    if table.confidence is not None:
        conf = table.confidence
        logger.info(
            "NeuralFoil analysis_confidence: min %.3g, median %.3g; %.1f %% of points below 0.5",
            conf.min(),
            np.median(conf),
            100.0 * np.mean(conf < 0.5),
        )
    if nf_ == 1:
        logger.warning(
            "the polar has one flap deflection (%g deg): flap deflections will not change it", table.flap_deg[0]
        )
    logger.info("wrote %s: %d rows", output, len(df))
    return table
