"""Generation of the ARES-C aerodynamic database (Table 2.1): the physics of each table row.

Two components, each a full regular grid computed with the real-section lifting line
(:meth:`perchpipe.aero.liftingline.LiftingLineSystem.solve_sections`):

* **wing-body** over (α, i_w, δa), plus the downwash angle at the tail from the wing's
  vortex system for each boom angle θ_b (the tail moves with the boom, so the table's
  fourth axis is θ_b; the wing-body loads do not depend on it); every load and the downwash
  also as the centre body's share (``*_body``: the stations that do not rotate with i_w);
* **tail** (the V-tail's pitch-plane forces) over (α_tail, δe).

Coefficient conventions: wing-body C_L, C_D, C_M on S and c̄ of the wing, C_M about the
nose (x = 0), nose-up positive. Tail C_L (pitch plane, × cos²Γ), C_D and C_M about its
quarter chord, on the tail's true area and its mean chord. The shards and their files are
:mod:`perchpipe.stages.aero`; the lookups are :mod:`perchpipe.aero.database`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from perchpipe.aero import liftingline
from perchpipe.aero.database import COMPONENTS
from perchpipe.aero.polars import PolarTable
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.tools.io import Progress

FloatArray = NDArray[np.float64]
log = logging.getLogger("perchpipe.aero.tables")


def grid_values(spec: Mapping[str, float]) -> FloatArray:
    """Inclusive grid ``start, start + step, ..., stop`` (stop must be reached to 1e-9)."""
    start, stop, step = float(spec["start"]), float(spec["stop"]), float(spec["step"])
    n = int(round((stop - start) / step)) + 1
    values = start + step * np.arange(n)
    if n < 1 or abs(values[-1] - stop) > 1e-9 * max(1.0, abs(stop)):
        raise ValueError(f"grid {dict(spec)}: (stop - start) must be a whole number of steps")
    return values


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
    # Γ/U at panel centres from G: y0 f_n(φ_c) ((1.17)).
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
