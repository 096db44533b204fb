"""Aerodynamic database of the ARES-C over its morphing parameters (spec §2.2, Table 2.1).

Two components, each a full regular grid computed with the real-section lifting line
(:meth:`perchpipe.aero.liftingline.LiftingLineSystem.solve_sections`):

* **wing-body** over (α, i_w, δa), plus the downwash angle at the tail from the wing's
  vortex system for each boom angle θ_b (the tail moves with the boom, so the table's
  fourth axis is θ_b; the wing-body loads do not depend on it); every load and the downwash
  also as the centre body's share (``*_body``: the stations that do not rotate with i_w),
  which the lookups continue beyond the incidence axis differently from the wings'
  (:func:`continue_incidence`);
* **tail** (the V-tail's pitch-plane forces) over (α_tail, δe).

The grid is split into shards (:func:`run_shard`, one Snakemake job each) and gathered
(:func:`gather`); :class:`AeroDatabase` is the lookup every later stage uses.

Coefficient conventions: wing-body C_L, C_D, C_M on S and c̄ of the wing, C_M about the
nose (x = 0), nose-up positive. Tail C_L (pitch plane, × cos²Γ), C_D and C_M about its
quarter chord, on the tail's true area and its mean chord.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.interpolate import RegularGridInterpolator
from scipy.sparse.linalg import spsolve

from perchpipe.aero import liftingline
from perchpipe.aero.polars import PolarTable
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.tools.io import Progress, configure_job_log, read_parquet, write_parquet

FloatArray = NDArray[np.float64]
log = logging.getLogger("perchpipe.aero.aerotable")

WINGBODY_AXES = ("alpha_deg", "incidence_deg", "flaperon_deg", "boom_deg")
TAIL_AXES = ("alpha_tail_deg", "elevator_deg")
#: Outputs of the wing-body lookups: the whole wing-body, then the centre body's share (the
#: wings' share is the difference); Chapter 3 blends each part with its own mixing state.
WINGBODY_COLUMNS = ("CL", "CD", "CM_nose", "downwash_tail_deg", "CL_body", "CD_body", "CM_nose_body")
#: the centre body's share of each whole-wing-body column (stations that do not rotate with i_w)
BODY_SHARE = {"CL": "CL_body", "CD": "CD_body", "CM_nose": "CM_nose_body", "downwash_tail_deg": "downwash_body_deg"}
#: where the body's (C_L, C_D, C_M,nose) are among the wing-body lookups' outputs
BODY_OUTPUTS = tuple(WINGBODY_COLUMNS.index(BODY_SHARE[c]) for c in ("CL", "CD", "CM_nose"))
TAIL_COLUMNS = ("CL", "CD", "CM_c4")
COMPONENTS = ("wingbody", "tail")


def grid_values(spec: Mapping[str, float]) -> FloatArray:
    """Inclusive grid ``start, start + step, ..., stop`` (stop must be reached to 1e-9)."""
    start, stop, step = float(spec["start"]), float(spec["stop"]), float(spec["step"])
    n = int(round((stop - start) / step)) + 1
    values = start + step * np.arange(n)
    if n < 1 or abs(values[-1] - stop) > 1e-9 * max(1.0, abs(stop)):
        raise ValueError(f"grid {dict(spec)}: (stop - start) must be a whole number of steps")
    return values


def parse_scatteritem(item: str) -> tuple[int, int]:
    """``"2-of-4"`` -> (1, 4): zero-based shard index and shard count."""
    try:
        index, count = item.split("-of-")
        i, n = int(index), int(count)
    except ValueError as exc:
        raise ValueError(f"scatter item {item!r} is not of the form 'K-of-N'") from exc
    if not 1 <= i <= n:
        raise ValueError(f"scatter item {item!r}: K must be in 1..N")
    return i - 1, n


def shard_slice(total: int, index: int, count: int) -> slice:
    """Contiguous, balanced slice of ``range(total)`` for shard ``index`` of ``count``."""
    bounds = np.linspace(0, total, count + 1).round().astype(int)
    return slice(int(bounds[index]), int(bounds[index + 1]))


# --- section tables --------------------------------------------------------------


def reynolds_numbers(chord_m: FloatArray, cfg: Mapping[str, Any]) -> FloatArray:
    return float(cfg["rho_kgpm3"]) * float(cfg["reference_speed_mps"]) * chord_m / float(cfg["viscosity_pas"])


def section_tables(
    system: liftingline.LiftingLineSystem,
    polars: Mapping[str, PolarTable],
    flap_deg: Sequence[float],
    flapped: NDArray[np.bool_],
    cfg: Mapping[str, Any],
) -> liftingline.SectionTables:
    """Lofted section polars at the system's stations, one variant per flap deflection.

    Station ν mixes the airfoils of ``planform.airfoil_stations`` with linear lofting weights;
    stations where ``flapped`` is true take the deflected polar, the others the undeflected one.
    """
    alpha_deg = grid_values(cfg["section_alpha_deg"])
    names, weights = system.planform.airfoil_weights(system.y)
    missing = [n for n in names if n not in polars]
    if missing:
        raise KeyError(f"no polar for airfoil(s) {missing}; have {sorted(polars)}")
    reynolds = reynolds_numbers(system.chord_m, cfg)
    shape = (len(flap_deg), system.m, alpha_deg.size)
    out = {k: np.zeros(shape) for k in ("cl", "cd", "cm")}
    clean = {n: polars[n].curves(0.0, reynolds, alpha_deg) for n in names}
    for k, delta in enumerate(flap_deg):
        for j, name in enumerate(names):
            deflected = polars[name].curves(float(delta), reynolds, alpha_deg)
            for c, key in enumerate(("cl", "cd", "cm")):
                values = np.where(flapped[:, None], deflected[c], clean[name][c])
                out[key][k] += weights[j][:, None] * values
    return liftingline.SectionTables(np.radians(alpha_deg), out["cl"], out["cd"], out["cm"])


# --- downwash at the tail ----------------------------------------------------------


def _segment(p, a, b):
    """Velocity at points p (P, 3) from unit segments a->b (H, 3): (P, H, 3)."""
    r1 = p[:, None, :] - a[None, :, :]
    r2 = p[:, None, :] - b[None, :, :]
    cross = np.cross(r1, r2)
    c2 = np.sum(cross**2, axis=-1)
    n1, n2 = np.linalg.norm(r1, axis=-1), np.linalg.norm(r2, axis=-1)
    r0 = b - a
    dot = np.sum(r0[None] * (r1 / n1[..., None] - r2 / n2[..., None]), axis=-1)
    return cross * (dot / (4.0 * np.pi * c2))[..., None]


def _leg(p, a, d, core2):
    """Velocity from unit semi-infinite filaments starting at a (H, 3) along unit d (3,)."""
    r = p[:, None, :] - a[None, :, :]
    cross = np.cross(d[None, None, :], r)
    c2 = np.sum(cross**2, axis=-1) + core2
    factor = (1.0 + r @ d / np.linalg.norm(r, axis=-1)) / (4.0 * np.pi * c2)
    return cross * factor[..., None]


def tail_downwash_matrix(
    system: liftingline.LiftingLineSystem,
    alpha_rad: FloatArray,
    tail_x_m: FloatArray,
    tail_z_m: FloatArray,
    tail_half_span_m: float,
    *,
    n_panels: int = 120,
    n_points: int = 9,
    core_m: float = 0.05,
) -> FloatArray:
    """Rows W (len(alpha), len(tail_x), m) with downwash angle ε_t = W · G at the tail.

    The wing's circulation (the Multhopp series through G) is laid on ``n_panels`` horseshoe
    vortices along the quarter-chord line, with trailing legs along the freestream (so the
    tail's height above the wake changes with α and with the boom). ε_t is the mean over
    ``n_points`` points across the tail's projected span of −(v · n)/U∞, with n the upward
    normal to the freestream; legs get a ``core_m`` vortex core so a tail inside the sheet
    stays finite.
    """
    planform, m = system.planform, system.m
    y0 = planform.semispan
    phi_e = np.linspace(np.pi, 0.0, n_panels + 1)  # left tip -> right tip
    y_e = y0 * np.cos(phi_e)
    edges = np.stack([planform.x_qc(y_e), y_e, np.zeros_like(y_e)], axis=1)
    phi_c = 0.5 * (phi_e[:-1] + phi_e[1:])
    k = np.arange(1, m + 1)
    # Γ/U at panel centres from G: y0 f_n(φ_c) (spec eq. 17).
    interp = y0 * (2.0 / (m + 1)) * np.sin(np.outer(phi_c, k)) @ np.sin(np.outer(k, system.phi))
    y_pts = np.linspace(-tail_half_span_m, tail_half_span_m, n_points)
    W = np.empty((alpha_rad.size, tail_x_m.size, m))
    for i, a in enumerate(alpha_rad):  # a handful of grid angles, not table rows
        d = np.array([np.cos(a), 0.0, np.sin(a)])
        normal = np.array([-np.sin(a), 0.0, np.cos(a)])
        for j, (xt, zt) in enumerate(zip(tail_x_m, tail_z_m)):
            p = np.stack([np.full(n_points, xt), y_pts, np.full(n_points, zt)], axis=1)
            v = (
                _segment(p, edges[:-1], edges[1:])
                + _leg(p, edges[1:], d, core_m**2)
                - _leg(p, edges[:-1], d, core_m**2)
            )
            per_panel = -np.mean(v @ normal, axis=0)  # (H,) downwash per unit Γ/U
            W[i, j] = per_panel @ interp
    return W


# --- table computation ---------------------------------------------------------------


@dataclass(frozen=True)
class ComponentSetup:
    """What one component's shards need: its factored system and its section tables."""

    system: liftingline.LiftingLineSystem
    tables: liftingline.SectionTables
    deflections_deg: FloatArray
    wing: ac_mod.WingSpec | None
    tail: ac_mod.TailSpec


def setup(
    component: str,
    wing: ac_mod.WingSpec | None,
    tail: ac_mod.TailSpec,
    polars: Mapping[str, PolarTable],
    cfg: Mapping[str, Any],
) -> ComponentSetup:
    """Factor the component's lifting-line system and loft its section polars.

    The wing-body needs the tail's geometry too (where its downwash is evaluated); the tail
    needs only its own, so tail settings never touch the wing-body table.
    """
    m = int(cfg["m"])
    if component == "wingbody":
        if wing is None:
            raise ValueError("the wing-body table needs the wing definition")
        system = liftingline.build(ac_mod.wing_planform(wing), m=m, M=m)
        flaps = grid_values(cfg["wingbody"]["flaperon_deg"])
        flapped = ac_mod.flaperon_stations(wing, system.y)
    elif component == "tail":
        system = liftingline.build(ac_mod.tail_planform(tail), m=m, M=m)
        flaps = grid_values(cfg["tail"]["elevator_deg"])
        flapped = np.ones(system.m, dtype=bool)  # ruddervators span the tail
    else:
        raise ValueError(f"unknown aero component {component!r}; expected one of {COMPONENTS}")
    return ComponentSetup(system, section_tables(system, polars, flaps, flapped, cfg), flaps, wing, tail)


def _solver_options(cfg: Mapping[str, Any]) -> dict[str, Any]:
    return {"tol_rad": float(cfg["tolerance_rad"]), "max_iter": int(cfg["max_iterations"])}


def wingbody_cases(cfg: Mapping[str, Any]) -> tuple[FloatArray, FloatArray, FloatArray]:
    """All (α, i_w, δa) combinations, flattened in C order."""
    g = cfg["wingbody"]
    mesh = np.meshgrid(
        grid_values(g["alpha_deg"]), grid_values(g["incidence_deg"]), grid_values(g["flaperon_deg"]), indexing="ij"
    )
    return tuple(x.ravel() for x in mesh)  # type: ignore[return-value]


def tail_cases(cfg: Mapping[str, Any]) -> tuple[FloatArray, FloatArray]:
    g = cfg["tail"]
    mesh = np.meshgrid(grid_values(g["alpha_deg"]), grid_values(g["elevator_deg"]), indexing="ij")
    return tuple(x.ravel() for x in mesh)  # type: ignore[return-value]


#: Cases solved together: bounds the (cases × stations) work arrays to a few tens of MB.
CHUNK_CASES = 4096


def _solve_chunked(s: ComponentSetup, alpha_deg, variant, twist, cfg) -> liftingline.LiftingLineResult:
    """solve_sections over chunks of cases, concatenated (memory stays flat for 10^6-row tables)."""
    parts = []
    progress = Progress(log, f"{'wing-body' if s.wing is not None else 'tail'} lifting-line cases", alpha_deg.size)
    for start in range(0, alpha_deg.size, CHUNK_CASES):
        sl = slice(start, start + CHUNK_CASES)
        parts.append(
            s.system.solve_sections(
                np.radians(alpha_deg[sl]),
                s.tables,
                variant[sl],
                extra_twist_rad=None if twist is None else twist[sl],
                **_solver_options(cfg),
            )
        )
        progress.update(parts[-1].CL.shape[0])
    if len(parts) == 1:
        return parts[0]
    fields = {}
    for name in liftingline.LiftingLineResult.__dataclass_fields__:
        first = getattr(parts[0], name)
        per_case = (
            isinstance(first, np.ndarray)
            and first.shape[:1] == (min(CHUNK_CASES, alpha_deg.size),)
            and name not in ("y", "chord_m", "x_qc_m")
        )
        fields[name] = np.concatenate([getattr(p, name) for p in parts]) if per_case else first
    return liftingline.LiftingLineResult(**fields)


def compute_wingbody(s: ComponentSetup, cfg: Mapping[str, Any], rows: slice = slice(None)) -> pd.DataFrame:
    """Wing-body loads for the (α, i_w, δa) cases in ``rows``, expanded over the boom angles."""
    alpha, inc, flap = (x[rows] for x in wingbody_cases(cfg))
    boom = grid_values(cfg["wingbody"]["boom_deg"])
    variant = np.searchsorted(s.deflections_deg, flap)
    outboard = ac_mod.incidence_stations(s.wing, s.system.y)
    res = _solve_chunked(s, alpha, variant, np.radians(inc)[:, None] * outboard[None, :], cfg)
    # Downwash at the tail: one W per (grid α, boom); cases pick theirs by index.
    alpha_grid = np.unique(alpha)
    tx, tz = ac_mod.tail_position(s.tail, np.radians(boom))
    half_span = 0.5 * s.tail.panel_span_m * np.cos(np.radians(s.tail.dihedral_deg))
    W = tail_downwash_matrix(s.system, np.radians(alpha_grid), tx, tz, half_span)
    ia = np.searchsorted(alpha_grid, alpha)
    G = res.gamma / s.system.planform.semispan
    eps_t = np.einsum("nbm,nm->nb", W[ia], G)  # (cases, booms)
    # The centre body's share (the stations that do not rotate with i_w): Chapter 3 blends the
    # body and the wings with their own mixing states, and holds the body's share beyond the
    # i_w axis (continue_incidence). The downwash is linear in the circulation, so it splits
    # the same way.
    body = ~outboard
    CL_body, CD_body, CM_body = s.system.integrate(res.cl, res.cd, res.cm, stations=body)
    eps_body = np.einsum("nbm,nm->nb", W[ia], np.where(body[None, :], G, 0.0))
    n, nb = alpha.size, boom.size
    frame = pd.DataFrame(
        {
            "alpha_deg": np.repeat(alpha, nb),
            "incidence_deg": np.repeat(inc, nb),
            "flaperon_deg": np.repeat(flap, nb),
            "boom_deg": np.tile(boom, n),
            "CL": np.repeat(res.CL, nb),
            "CD": np.repeat(res.CD, nb),
            "CDi": np.repeat(res.CDi, nb),
            "CM_nose": np.repeat(res.CM, nb),
            "x_cp_m": np.repeat(res.x_cp, nb),
            "downwash_tail_deg": np.degrees(eps_t).ravel(),
            "CL_body": np.repeat(CL_body, nb),
            "CD_body": np.repeat(CD_body, nb),
            "CM_nose_body": np.repeat(CM_body, nb),
            "downwash_body_deg": np.degrees(eps_body).ravel(),
            "converged": np.repeat(res.converged, nb),
            "iterations": np.repeat(res.iterations, nb),
            "residual_rad": np.repeat(res.residual_rad, nb),
            "in_polar_range": np.repeat(res.in_polar_range, nb),
        }
    )
    return frame


def compute_tail(s: ComponentSetup, cfg: Mapping[str, Any], rows: slice = slice(None)) -> pd.DataFrame:
    """Tail loads for the (α_tail, δe) cases in ``rows`` (pitch-plane lift × cos²Γ)."""
    alpha, elev = (x[rows] for x in tail_cases(cfg))
    variant = np.searchsorted(s.deflections_deg, elev)
    res = _solve_chunked(s, alpha, variant, None, cfg)
    k = s.tail.pitch_factor
    x_qc = float(s.system.planform.x_qc(0.0))
    cm_c4 = res.CM + res.CL * x_qc / res.mac  # moment moved from the root LE to the quarter chord
    return pd.DataFrame(
        {
            "alpha_tail_deg": alpha,
            "elevator_deg": elev,
            "CL": k * res.CL,
            "CL_flat": res.CL,
            "CD": res.CD,
            "CDi": res.CDi,
            "CM_c4": k * cm_c4,
            "converged": res.converged,
            "iterations": res.iterations,
            "residual_rad": res.residual_rad,
            "in_polar_range": res.in_polar_range,
        }
    )


# --- stage entry points -----------------------------------------------------------------


def _load_polars(paths: Mapping[str, str]) -> dict[str, PolarTable]:
    return {name: PolarTable.from_frame(read_parquet(path, expected="polars")[0], name) for name, path in paths.items()}


def run_shard(
    *,
    component: str,
    scatteritem: str,
    cfg: Mapping[str, Any],
    geometry: Mapping[str, Any],
    polars: Mapping[str, str],
    output: str,
    log_path: str | None = None,
) -> pd.DataFrame:
    """Compute one shard of ``component`` ("wingbody" or "tail") and write it atomically.

    ``geometry`` holds the aircraft's ``wing`` (wing-body only) and ``tail`` sections;
    ``polars`` maps airfoil keys to polar artifacts.
    """
    if component not in COMPONENTS:
        raise ValueError(f"unknown aero component {component!r}; expected one of {COMPONENTS}")
    index, count = parse_scatteritem(scatteritem)
    configure_job_log(log_path)
    wing = ac_mod.wing_from_mapping(geometry["wing"]) if component == "wingbody" else None
    tail = ac_mod.tail_from_mapping(geometry["tail"])
    s = setup(component, wing, tail, _load_polars(polars), cfg)
    total = len(wingbody_cases(cfg)[0]) if component == "wingbody" else len(tail_cases(cfg)[0])
    rows = shard_slice(total, index, count)
    frame = (compute_wingbody if component == "wingbody" else compute_tail)(s, cfg, rows)
    bad = int((~frame["converged"]).sum())
    log.info("%s shard %d/%d: %d cases, %d not converged", component, index + 1, count, rows.stop - rows.start, bad)
    write_parquet(
        frame,
        output,
        artifact=f"aero/{component}_shard",
        config_slice={"aero": cfg, "geometry": geometry},
        extra={"shard": index, "shards": count},
    )
    return frame


def gather(
    *, component: str, inputs: Sequence[str], cfg: Mapping[str, Any], geometry: Mapping[str, Any], output: str
) -> pd.DataFrame:
    """Concatenate shards, check the grid is complete and unique, and write the table."""
    frames = [read_parquet(p, expected=f"aero/{component}_shard")[0] for p in inputs]
    table = pd.concat(frames, ignore_index=True)
    axes = list(WINGBODY_AXES if component == "wingbody" else TAIL_AXES)
    table = table.sort_values(axes, kind="stable").reset_index(drop=True)
    if component == "wingbody":
        grids = [grid_values(cfg["wingbody"][k]) for k in ("alpha_deg", "incidence_deg", "flaperon_deg", "boom_deg")]
    else:
        grids = [grid_values(cfg["tail"][k]) for k in ("alpha_deg", "elevator_deg")]
    expected = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1).reshape(-1, len(axes))
    got = table[axes].to_numpy(dtype=float)
    if got.shape != expected.shape or not np.allclose(got, expected, rtol=0, atol=1e-9):
        raise ValueError(
            f"{component}: gathered {len(table)} rows from {len(inputs)} shards, expected the complete grid of "
            f"{len(expected)} rows without duplicates (a shard is missing, stale or repeated)"
        )
    not_converged = int((~table["converged"]).sum())
    extra = {
        "axes": axes,
        "rows": len(table),
        "not_converged": not_converged,
        "coefficients": (
            "wing-body: S, mac, C_M about the nose (*_body: the centre body's share, the stations "
            "that do not rotate with i_w); tail: true tail area, C_M about its quarter chord"
        ),
    }
    write_parquet(
        table, output, artifact=f"aero/{component}", config_slice={"aero": cfg, "geometry": geometry}, extra=extra
    )
    return table


class GridFunction:
    """Coefficients on a regular grid: linear or smooth interpolation, linear beyond the grid.

    ``values`` has the grid's shape, optionally with a trailing axis of several coefficients
    evaluated together (then the result has that trailing axis too). ``method`` "linear" is a
    direct multilinear interpolation (fast for the few-point queries of an ODE right-hand side);
    any other :class:`scipy.interpolate.RegularGridInterpolator` method ("cubic", "pchip", ...)
    goes through scipy. Outside the grid the value is continued linearly from the nearest grid
    point with the interpolant's gradient there, so attached-flow coefficients extend linearly
    (spec §3.2) instead of being clamped or blowing up.
    """

    def __init__(self, axes: Sequence[FloatArray], values: FloatArray, method: str = "linear"):
        self.axes = [np.asarray(a, dtype=float) for a in axes]
        self.method = method
        self.values = np.asarray(values, dtype=float)
        self._multi = self.values.ndim == len(self.axes) + 1
        self._lo = np.array([a[0] for a in self.axes])
        self._hi = np.array([a[-1] for a in self.axes])
        self._h = np.array([1e-4 * (a[-1] - a[0]) if a.size > 1 else 1.0 for a in self.axes])
        self._flat = np.array([a.size == 1 for a in self.axes])
        if method == "linear":
            self._f = None
            live = [d for d in range(len(self.axes)) if not self._flat[d]]
            grid = np.array(np.meshgrid(*[[0, 1]] * len(live), indexing="ij")).reshape(len(live), -1).T
            self._corners = np.zeros((grid.shape[0], len(self.axes)), dtype=int)
            self._corners[:, live] = grid
            return
        # Spline methods solve for coefficients; the default iterative solver stops at ~1e-6,
        # so grid values would not be reproduced exactly. A direct sparse solve does.
        extra = {"solver": spsolve} if method in ("cubic", "quintic") else {}
        too_short = [
            i for i, a in enumerate(self.axes) if 1 < a.size < {"cubic": 4, "quintic": 6, "pchip": 4}.get(method, 2)
        ]
        if too_short:
            raise ValueError(
                f"method {method!r} needs more grid points on axes {too_short} (sizes {[a.size for a in self.axes]})"
            )
        self._f = RegularGridInterpolator(
            self.axes, self.values, method=method, bounds_error=False, fill_value=None, **extra
        )

    def _multilinear(self, pts: FloatArray) -> FloatArray:
        """Multilinear interpolation, continued linearly beyond the grid."""
        n_pts, n_dim = pts.shape
        index = np.zeros((n_pts, n_dim), dtype=int)
        frac = np.zeros((n_pts, n_dim))
        for d, a in enumerate(self.axes):
            if a.size > 1:
                i = np.clip(np.searchsorted(a, pts[:, d], side="right") - 1, 0, a.size - 2)
                index[:, d] = i
                frac[:, d] = (pts[:, d] - a[i]) / (a[i + 1] - a[i])
        corners = self._corners  # (C, d) 0/1 offsets over the non-flat axes
        idx = index[None, :, :] + corners[:, None, :]
        v = self.values[tuple(idx[..., d] for d in range(n_dim))]  # (C, P[, k])
        # Inside the edge cell (fractions clipped to [0, 1]), then the tangent continuation
        # Σ_d ∂f/∂x_d Δx_d: linear in each direction and without the multilinear cross terms,
        # the same continuation as the spline methods and the CasADi lookups.
        clipped = np.clip(frac, 0.0, 1.0)
        factors = np.where(corners[:, None, :] == 1, clipped[None], 1.0 - clipped[None])  # (C, P, d)
        out = np.einsum("cp,cp...->p...", np.prod(factors, axis=2), v)
        beyond = frac - clipped
        for d in np.nonzero(np.any(beyond != 0.0, axis=0))[0]:
            others = np.prod(np.delete(factors, d, axis=2), axis=2)  # (C, P)
            dweight = np.where(corners[:, d] == 1, 1.0, -1.0)[:, None] * others
            deriv = np.einsum("cp,cp...->p...", dweight, v)
            out = out + deriv * (beyond[:, d][:, None] if self._multi else beyond[:, d])
        return out

    def __call__(self, *coords: FloatArray) -> FloatArray:
        pts = np.stack(np.broadcast_arrays(*[np.asarray(c, dtype=float) for c in coords]), axis=-1)
        shape = pts.shape[:-1]
        pts = pts.reshape(-1, len(self.axes))
        tail_shape = self.values.shape[-1:] if self._multi else ()
        if self._f is None:
            return self._multilinear(pts).reshape(shape + tail_shape)
        inside = np.clip(pts, self._lo, self._hi)
        value = self._f(inside)
        outside = (pts != inside) & ~self._flat
        if np.any(outside):
            for d in np.nonzero(outside.any(axis=0))[0]:
                rows = outside[:, d]
                step = np.where(inside[rows, d] >= self._hi[d], -self._h[d], self._h[d])
                probe = inside[rows].copy()
                probe[:, d] += step
                slope = (self._f(probe) - self._f(inside[rows])) / (step[:, None] if self._multi else step)
                delta = pts[rows, d] - inside[rows, d]
                value[rows] += slope * (delta[:, None] if self._multi else delta)
        return value.reshape(shape + tail_shape)


def _grid(table: pd.DataFrame, axes: Sequence[str], columns: Sequence[str]) -> tuple[list[FloatArray], FloatArray]:
    """The grid axes and the ``columns`` on them, (columns, n1, ..., nd), one sort of the table."""
    coords = [np.unique(table[a].to_numpy()) for a in axes]
    ordered = table.sort_values(list(axes))
    return coords, np.stack([ordered[c].to_numpy().reshape([x.size for x in coords]) for c in columns])


def _linear_along_first_axis(x: FloatArray, values: FloatArray, x_new: FloatArray) -> FloatArray:
    """``values`` (outputs first, then the axis ``x``, then any others) at ``x_new`` along
    ``x``: linear inside, continued with the end intervals' slopes beyond (as GridFunction)."""
    i = np.clip(np.searchsorted(x, x_new, side="right") - 1, 0, x.size - 2)
    t = ((x_new - x[i]) / (x[i + 1] - x[i])).reshape((1, -1) + (1,) * (values.ndim - 2))
    lo, hi = np.take(values, i, axis=1), np.take(values, i + 1, axis=1)
    return lo + (hi - lo) * t


def continue_incidence(
    alpha_deg: FloatArray,
    incidence_deg: FloatArray,
    totals: FloatArray,
    body: FloatArray,
    step_deg: float = 5.0,
    follows: Mapping[int, int] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The wing-body table continued beyond its wing-incidence axis, so that Table 3.1's
    i_w = ±90° reads bounded, physical attached loads (spec §3.2: attached coefficients
    extend linearly in each surface's own angle; the blend weights them out in separated flow).

    ``totals`` and ``body`` (outputs, α, i_w, ...) hold the whole wing-body and the centre
    body's share (its stations' loads). Beyond an axis end i_e, at i_w = i_e + Δ:

    * the body's share is held at i_e (the body does not rotate with the wings);
    * the wings' share (totals − body) is theirs at (α + Δ, i_e): the outboard panels are at
      the local angle α + i_w, which the table's α axis covers (and continues linearly beyond,
      with its end slopes). The panels' drag and moment thus follow their own polar: a linear
      continuation along i_w instead (an end interval's slope, or the secant over the axis)
      carries the axis end's negative stall out to ±90°, or lets the convex drag fall below
      zero past i_w ≈ 3°, which the optimiser found.
    * What this leaves out: inside the axis the body's angle also sets the upwash it induces
      on the panels, and the table at (α + Δ, i_e) has the body at α + Δ, not α (on the
      synthetic thin-airfoil table, 0.007 of the wings' C_L per degree of Δ).
    * ``follows`` maps an output to the one it is proportional to, for the downwash at the
      tail: its α-dependence is also the wake's geometry (trailing legs along the freestream),
      which rotating the wings does not move. The wings' downwash changes with the wings' C_L
      at the same α, at the ratio Δε_w/ΔC_L,w of the two over the incidence axis.

    New nodes every ``step_deg`` out to (α range + one step) beyond each end: from there on
    every α node + Δ lies past the α axis, where the wings' share is linear in α + Δ, so a
    linear continuation of the returned grid in i_w (GridFunction, the padded B-splines) is
    the same rule out to any incidence. Continuous at i_e; within the axis, unchanged.
    Returns the incidence axis and both arrays on it.
    """
    if incidence_deg.size < 2 or alpha_deg.size < 2:
        return incidence_deg, totals, body
    count = int(np.ceil((alpha_deg[-1] - alpha_deg[0] + step_deg) / step_deg))
    offsets = step_deg * np.arange(1, count + 1)
    wings = totals - body
    # Δ(output)/Δ(lift) of the wings over the whole incidence axis, per α (and other axes)
    ratios = {}
    for output, lift in (follows or {}).items():
        span_lift = np.take(wings[lift], [-1], axis=1) - np.take(wings[lift], [0], axis=1)  # (α, 1, ...)
        span_out = np.take(wings[output], [-1], axis=1) - np.take(wings[output], [0], axis=1)
        usable = np.abs(span_lift) > 1e-9
        ratios[output] = np.where(usable, span_out / np.where(usable, span_lift, 1.0), 0.0)
    ends = []
    for edge, direction in ((0, -1.0), (-1, 1.0)):
        delta = direction * offsets
        edge_wings = np.take(wings, [edge], axis=2)[:, :, 0]  # (outputs, α, ...)
        # the wings' share at (α_j + Δ_k, i_e), shape (outputs, α·Δ, ...) -> (outputs, α, Δ, ...)
        shifted = _linear_along_first_axis(alpha_deg, edge_wings, (alpha_deg[:, None] + delta[None, :]).ravel())
        shifted = shifted.reshape(edge_wings.shape[:1] + (alpha_deg.size, delta.size) + edge_wings.shape[2:])
        for output, lift in (follows or {}).items():
            gained = shifted[lift] - np.take(wings[lift], [edge], axis=1)
            shifted[output] = np.take(wings[output], [edge], axis=1) + ratios[output] * gained
        held = np.repeat(np.take(body, [edge], axis=2), delta.size, axis=2)
        ends.append((incidence_deg[edge] + delta, shifted + held, held))
    (lo_axis, lo_total, lo_body), (hi_axis, hi_total, hi_body) = ends
    return (
        np.concatenate([lo_axis[::-1], incidence_deg, hi_axis]),
        np.concatenate([lo_total[:, :, ::-1], totals, hi_total], axis=2),
        np.concatenate([lo_body[:, :, ::-1], body, hi_body], axis=2),
    )


@dataclass(frozen=True)
class AeroDatabase:
    """Lookup of the gathered tables (angles in degrees as in the tables)."""

    wingbody: pd.DataFrame
    tail: pd.DataFrame
    meta: Mapping[str, Any]

    @classmethod
    def from_parquet(cls, wingbody_path: str, tail_path: str) -> AeroDatabase:
        wb, wb_meta = read_parquet(wingbody_path, expected="aero/wingbody")
        tl, tl_meta = read_parquet(tail_path, expected="aero/tail")
        return cls(wb, tl, {"wingbody": wb_meta, "tail": tl_meta})

    def grid(self, component: str) -> tuple[list[FloatArray], FloatArray]:
        """Axes and values (outputs first, in the order of :data:`WINGBODY_COLUMNS` /
        :data:`TAIL_COLUMNS`) of a component ("wb" or "tail") as every lookup reads it: the
        wing-body continued beyond its incidence axis by :func:`continue_incidence`."""
        if component == "tail":
            return _grid(self.tail, TAIL_AXES, TAIL_COLUMNS)
        if component != "wb":
            raise ValueError(f"unknown component {component!r}; expected 'wb' or 'tail'")
        missing = sorted(set(BODY_SHARE.values()) - set(self.wingbody.columns))
        if missing:
            raise ValueError(
                f"the wing-body table lacks the body-share columns {missing}: it was written by an "
                "older perchpipe; rerun the aero stage (snakemake -j2 results/aero/wingbody.parquet)"
            )
        wholes, shares = list(BODY_SHARE), list(BODY_SHARE.values())
        axes, values = _grid(self.wingbody, WINGBODY_AXES, wholes + shares)
        downwash, lift = wholes.index("downwash_tail_deg"), wholes.index("CL")
        axes[1], total_values, body_values = continue_incidence(
            axes[0], axes[1], values[: len(wholes)], values[len(wholes) :], follows={downwash: lift}
        )
        # in the order of WINGBODY_COLUMNS (the body's downwash only feeds the rule)
        continued = dict(zip(wholes + shares, [*total_values, *body_values]))
        return axes, np.stack([continued[c] for c in WINGBODY_COLUMNS])

    def interpolants(self, method: str = "linear") -> dict[str, GridFunction]:
        """GridFunctions of every coefficient: ``wb_CL(α, i_w, δa, θ_b)``, ``tail_CL(α_t, δe)``, ...

        ``wb_all`` and ``tail_all`` return all of a component's coefficients at once, in the
        order of :data:`WINGBODY_COLUMNS` / :data:`TAIL_COLUMNS` (grids of :meth:`grid`).
        """
        out = {}
        for prefix, columns in (("wb", WINGBODY_COLUMNS), ("tail", TAIL_COLUMNS)):
            axes, values = self.grid(prefix)
            for column, v in zip(columns, values):
                out[f"{prefix}_{column}"] = GridFunction(axes, v, method)
            # all coefficients of a component in one call (trailing axis in the order above)
            out[f"{prefix}_all"] = GridFunction(axes, np.moveaxis(values, 0, -1), method)
        return out


#: Extra nodes beyond each end of an axis, in steps of that end's spacing, for the B-spline
#: lookups: the table is continued linearly there, so the spline is (nearly) the linear
#: continuation of :class:`GridFunction` out to 113 steps without clamping. The offsets grow
#: by 1.5 per node: faster growth (2 or 4) leaves the spline fit (measured with CasADi's) so
#: ill-conditioned that in 3-D it no longer reproduces the table at its own nodes.
_PAD_STEPS = tuple(float(np.sum(1.5 ** np.arange(k + 1))) for k in range(10))


def _pad_linearly(axes: Sequence[FloatArray], values: FloatArray) -> tuple[list[FloatArray], FloatArray]:
    """Continue ``values`` (outputs first, then one axis per entry of ``axes``) linearly beyond
    every axis with the slope of its end interval, at the offsets :data:`_PAD_STEPS`."""
    out_axes = []
    for k, a in enumerate(axes):
        ax = 1 + k
        if a.size < 2:
            out_axes.append(a)
            continue
        lo_step, hi_step = a[1] - a[0], a[-1] - a[-2]
        first, second = np.take(values, [0], axis=ax), np.take(values, [1], axis=ax)
        last, before = np.take(values, [-1], axis=ax), np.take(values, [-2], axis=ax)
        below = [first - (first * 0 + (second - first)) * n for n in _PAD_STEPS[::-1]]
        above = [last + (last - before) * n for n in _PAD_STEPS]
        values = np.concatenate([*below, values, *above], axis=ax)
        out_axes.append(
            np.concatenate([a[0] - lo_step * np.array(_PAD_STEPS[::-1]), a, a[-1] + hi_step * np.array(_PAD_STEPS)])
        )
    return out_axes, values


SPLINE_DEGREE = 3
#: the output of each table whose α-derivative the EOM need (downwash gradient, tail lift slope)
SLOPE_COLUMNS = {"wb": "downwash_tail_deg", "tail": "CL"}


def tensor_spline_coefficients(axes: Sequence[FloatArray], values: FloatArray) -> tuple[list[list[float]], FloatArray]:
    """Knots and coefficients of the tensor-product cubic spline that interpolates ``values``
    (outputs first, then one axis per entry of ``axes``) at every grid node, not-a-knot ends.

    The interpolation conditions are separable, (B_1 ⊗ … ⊗ B_d) c = v, so the coefficients are
    the 1-D fits applied along one axis after another (SciPy's ``make_interp_spline``): a few
    milliseconds for the padded 3-D wing-body table, where CasADi's ``interpolant("bspline")``
    solves the whole Kronecker system at once (about 25 s; the two agree to 1e-10, tested).
    """
    from scipy.interpolate import make_interp_spline

    coefficients = np.asarray(values, dtype=float)
    knots = []
    for k, axis in enumerate(axes):
        spline = make_interp_spline(np.asarray(axis, dtype=float), coefficients, k=SPLINE_DEGREE, axis=1 + k)
        coefficients = np.moveaxis(spline.c, 0, 1 + k)  # make_interp_spline puts the axis first
        knots.append([float(t) for t in spline.t])
    return knots, coefficients


def spline_derivative_first_axis(
    knots: Sequence[Sequence[float]],
    coefficients: FloatArray,
) -> tuple[list[list[float]], FloatArray]:
    """Knots and coefficients of ∂S/∂x_1 of the tensor spline S (``coefficients``: outputs
    first, then one axis per knot vector): degree one lower along the first axis, with
    d_i = k (c_{i+1} − c_i) / (t_{i+k+1} − t_{i+1}) (de Boor, *A Practical Guide to Splines*, X (15))."""
    t = np.asarray(knots[0], dtype=float)
    c = np.asarray(coefficients, dtype=float)
    n, k = c.shape[1], SPLINE_DEGREE
    span = (t[k + 1 : n + k] - t[1:n]).reshape((1, n - 1) + (1,) * (c.ndim - 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(span > 0.0, k * np.diff(c, axis=1) / np.where(span > 0.0, span, 1.0), 0.0)
    return [list(t[1:-1]), *[list(kn) for kn in knots[1:]]], d


def casadi_interpolants(
    database: AeroDatabase,
    method: str = "bspline",
    fixed: Mapping[str, float] | None = None,
    components: tuple[str, ...] = ("wb", "tail"),
) -> dict[str, Any]:
    """CasADi Functions of the tables for direct collocation (exact derivatives).

    ``wb(α, i_w, δa, θ_b) ->`` the outputs of :data:`WINGBODY_COLUMNS` (C_L, C_D, C_M_nose, ε_deg,
    then the centre body's C_L, C_D, C_M_nose) and ``tail(α_t, δe) -> [C_L, C_D, C_M_c4]``
    (degrees, as the tables; the grids of :meth:`AeroDatabase.grid`); ``components`` picks which of the two to build. ``method`` is CasADi's "bspline" (smooth, for IPOPT) or "linear".
    The "bspline" lookups come with ``wb_slope`` (dε/dα) and ``tail_slope`` (dC_L,t/dα_t), per
    degree, the exact α-derivatives of those splines (:func:`spline_derivative_first_axis`).
    Beyond the grid the value is continued linearly with the slope at the boundary, as
    :class:`GridFunction` does (spec §3.2: attached coefficients extend linearly; the blend
    weights them out in separated flow): exactly for "linear"; for "bspline" by fitting the
    spline to the table padded with linearly continued nodes (:func:`_pad_linearly`, 113 steps
    beyond each end), so the spline needs no clamping or slope terms inside that reach; the
    spline interpolates the padded table (:func:`tensor_spline_coefficients`).

    ``fixed`` maps axis names (e.g. ``{"flaperon_deg": 0.0}``) to values that an optimisation
    holds constant; the table is sliced there first (the values must be grid nodes) and the
    Function ignores those inputs. A d-dimensional cubic B-spline costs 4^d basis products per
    evaluation, and its Hessian far more, so a conventional aircraft's 1-D wing-body slice is
    much cheaper to optimise over than the full 4-D table.
    """
    import casadi as ca

    fixed = dict(fixed or {})
    unknown = set(fixed) - set(WINGBODY_AXES) - set(TAIL_AXES)
    if unknown:
        raise ValueError(f"fixed: unknown table axes {sorted(unknown)}")
    out: dict[str, Any] = {}
    for name, axes_names, columns in (("wb", WINGBODY_AXES, WINGBODY_COLUMNS), ("tail", TAIL_AXES, TAIL_COLUMNS)):
        if name not in components:
            continue
        grid_axes, values = database.grid(name)  # (outputs, n1, ..., nd)
        axes = [np.asarray(a, dtype=float) for a in grid_axes]
        free = []
        index: list[Any] = [slice(None)]
        for k, axis_name in enumerate(axes_names):
            if axis_name in fixed:
                hits = np.flatnonzero(np.isclose(axes[k], fixed[axis_name], atol=1e-9))
                if hits.size != 1:
                    raise ValueError(
                        f"fixed {axis_name}={fixed[axis_name]} is not a node of the {name} grid {axes[k].tolist()}"
                    )
                index.append(int(hits[0]))
            else:
                index.append(slice(None))
                free.append(k)
        values = values[tuple(index)]
        sub_axes = [axes[k] for k in free]
        if method == "bspline":
            sub_axes, values = _pad_linearly(sub_axes, values)
            knots, coefficients = tensor_spline_coefficients(sub_axes, values)
            x = ca.MX.sym("x", len(axes))
            # beyond the padding the lookup is held constant (a B-spline outside its knots is not defined)
            xs = ca.fmin(
                ca.fmax(ca.vertcat(*[x[k] for k in free]), ca.DM([a[0] for a in sub_axes])),
                ca.DM([a[-1] for a in sub_axes]),
            )
            z = ca.MX.sym("z", len(sub_axes))
            spline = ca.bspline(
                z, ca.DM(coefficients.ravel(order="F")), knots, [SPLINE_DEGREE] * len(sub_axes), values.shape[0], {}
            )
            # never_inline: an SX-expanded NLP calls the spline (and its derivative splines) as
            # one node, as it would CasADi's interpolant; a BSpline node has no SX form
            lookup = ca.Function(f"{name}_bspline", [z], [spline], {"never_inline": True})
            out[name] = ca.Function(name, [x], [lookup(xs)])
            if free and free[0] == 0:
                # the α-derivative of the one output the EOM differentiate (dε/dα, dC_L,t/dα_t),
                # exactly, instead of two more lookups of every output at α ± 0.5°
                column = columns.index(SLOPE_COLUMNS[name])
                knots_d, slope_coefficients = spline_derivative_first_axis(knots, coefficients[column : column + 1])
                slope = ca.Function(
                    f"{name}_slope_bspline",
                    [z],
                    [
                        ca.bspline(
                            z,
                            ca.DM(slope_coefficients.ravel(order="F")),
                            knots_d,
                            [SPLINE_DEGREE - 1] + [SPLINE_DEGREE] * (len(sub_axes) - 1),
                            1,
                            {},
                        )
                    ],
                    {"never_inline": True},
                )
                # zero beyond the padding, where the lookup is held constant
                inside = ca.logic_and(ca.ge(x[0], sub_axes[0][0]), ca.le(x[0], sub_axes[0][-1]))
                out[f"{name}_slope"] = ca.Function(f"{name}_slope", [x], [inside * slope(xs)])
            continue
        # CasADi wants the output index fastest, then the grid axes in Fortran order.
        raw = ca.interpolant(f"{name}_raw", method, [list(a) for a in sub_axes], values.ravel(order="F"))
        z = ca.MX.sym("z", len(sub_axes))
        slope = ca.Function(f"{name}_slope", [z], [ca.jacobian(raw(z), z)])
        x = ca.MX.sym("x", len(axes))
        xs = ca.vertcat(*[x[k] for k in free])
        lo = ca.DM([a[0] for a in sub_axes])
        hi = ca.DM([a[-1] for a in sub_axes])
        inside = ca.fmin(ca.fmax(xs, lo), hi)
        value = raw(inside) + ca.mtimes(slope(inside), xs - inside)
        out[name] = ca.Function(name, [x], [value])
    return out
