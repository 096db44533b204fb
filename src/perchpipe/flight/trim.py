"""Trim of the ARES-C in straight flight, (2.11)–(2.16): the triangular solve.

With α, δa and the morphing parameters (i_w, θ_b, θ_t) given and γ = 0 (θ = α):

1. (2.14), C_M(α, δe) = 0 for the ruddervator δe (independent of V: q = 0, loads ∝ Q);
2. (2.15), −D sin α − L cos α + W cos θ = 0 for the speed V;
3. (2.16), T − D cos α + L sin α − W sin θ = 0 for the thrust T.

Every point is solved at once (vectorised over a δe grid, then refined by secant steps); a
point that cannot be trimmed keeps its row with a ``status`` saying why. The ``trim_sweep`` stage
(:mod:`perchpipe.stages.trim`) runs the sweep of Fig. 2.9 and the schedules of Figs 2.11–2.12.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from perchpipe.aircraft.loads import AircraftModel, Controls, loads

FloatArray = NDArray[np.float64]

TRIMMED, ELEVATOR_LIMIT, NO_LIFT = "trimmed", "elevator_limit", "no_lift"


def trim_points(
    model: AircraftModel,
    alpha_rad: FloatArray,
    flaperon_rad: FloatArray,
    incidence_rad: FloatArray,
    boom_rad: FloatArray,
    tail_incidence_rad: FloatArray,
    *,
    gamma_rad: float = 0.0,
    elevator_limits_rad: tuple[float, float] | None = None,
    n_grid: int = 161,
) -> pd.DataFrame:
    """Trim every point (arrays of equal length); returns one row per point with its status."""
    ac = model.aircraft
    lim = elevator_limits_rad or tuple(np.radians(ac.limits["elevator_deg"]))
    arrays = [
        np.atleast_1d(np.asarray(x, dtype=float))
        for x in (alpha_rad, flaperon_rad, incidence_rad, boom_rad, tail_incidence_rad)
    ]
    alpha, flap, inc, boom, tinc = np.broadcast_arrays(*arrays)
    n = alpha.size
    grid = np.linspace(lim[0], lim[1], n_grid)

    def cm(idx: NDArray[np.int_], de: FloatArray) -> FloatArray:
        out = np.empty(de.shape)
        # One model evaluation per point (the morph state is scalar in Controls), vectorised over δe.
        for k, i in enumerate(idx):
            c = Controls(
                elevator_rad=0.0,
                flaperon_rad=flap[i],
                incidence_rad=inc[i],
                boom_rad=boom[i],
                tail_incidence_rad=tinc[i],
            )
            out[k] = _cm_over_elevator(model, alpha[i], c, de[k])
        return out

    idx = np.arange(n)
    table = cm(idx, np.broadcast_to(grid, (n, n_grid)))
    sign = np.sign(table)
    change = sign[:, :-1] * sign[:, 1:] <= 0
    has_root = change.any(axis=1)
    j = np.where(has_root, np.argmax(change, axis=1), 0)
    lo, hi = grid[j], grid[np.minimum(j + 1, n_grid - 1)]
    f_lo, f_hi = table[idx, j], table[idx, np.minimum(j + 1, n_grid - 1)]
    de = np.where(f_hi != f_lo, lo - f_lo * (hi - lo) / (f_hi - f_lo), lo)
    for _ in range(3):  # secant refinement inside the bracket
        f_de = cm(idx, de[:, None])[:, 0]
        use_lo = np.sign(f_de) == np.sign(f_lo)
        lo, f_lo = np.where(use_lo, de, lo), np.where(use_lo, f_de, f_lo)
        hi, f_hi = np.where(use_lo, hi, de), np.where(use_lo, f_hi, f_de)
        de = np.where(f_hi != f_lo, lo - f_lo * (hi - lo) / (f_hi - f_lo), de)
    # No root: the ruddervator saturates; keep the limit that gets closest and say so.
    best = np.argmin(np.abs(table), axis=1)
    de = np.where(has_root, de, grid[best])
    cm_residual = cm(idx, de[:, None])[:, 0]

    W = ac.weight_N
    theta = alpha + gamma_rad
    rows = []
    for i in range(n):
        c = Controls(
            elevator_rad=de[i], flaperon_rad=flap[i], incidence_rad=inc[i], boom_rad=boom[i], tail_incidence_rad=tinc[i]
        )
        unit = loads(model, 1.0, alpha[i], 0.0, 0.0, c)  # coefficients; forces at V = 1 m/s
        rows.append((float(unit.CL), float(unit.CD), float(unit.alpha_tail_rad), bool(unit.in_database)))
    CL, CD, alpha_t, inside = (np.array(v) for v in zip(*rows))
    normal = CL * np.cos(alpha) + CD * np.sin(alpha)
    with np.errstate(invalid="ignore", divide="ignore"):
        V = np.where(normal > 0, np.sqrt(2.0 * W * np.cos(theta) / (model.rho_kgpm3 * model.S * normal)), np.nan)
    Q = 0.5 * model.rho_kgpm3 * V**2
    L, D = Q * model.S * CL, Q * model.S * CD
    T = D * np.cos(alpha) - L * np.sin(alpha) + W * np.sin(theta)
    status = np.where(~has_root, ELEVATOR_LIMIT, np.where(np.isfinite(V), TRIMMED, NO_LIFT))
    return pd.DataFrame(
        {
            "alpha_deg": np.degrees(alpha),
            "flaperon_deg": np.degrees(flap),
            "incidence_deg": np.degrees(inc),
            "boom_deg": np.degrees(boom),
            "tail_incidence_deg": np.degrees(tinc),
            "gamma_deg": np.degrees(gamma_rad) + 0 * alpha,
            "elevator_deg": np.degrees(de),
            "V_mps": V,
            "thrust_N": T,
            "thrust_to_weight": T / W,
            "power_W": T * V,
            "CL": CL,
            "CD": CD,
            "alpha_tail_deg": np.degrees(alpha_t),
            "cm_residual": cm_residual,
            "x_cg_m": model.mass(boom).x_cg_m,
            "status": status,
            "in_database": inside,
        }
    )


def _cm_over_elevator(model: AircraftModel, alpha: float, c: Controls, de: FloatArray) -> FloatArray:
    """C_M about the c.g. for many δe at one (α, morph state), q = α̇ = 0: the loads, vectorised over δe."""
    de = np.asarray(de, dtype=float)
    return loads(model, 10.0, np.full(de.shape, alpha), 0.0, 0.0, c.with_(elevator_rad=de)).CM


def sweep(model: AircraftModel, alpha_deg: Sequence[float], flaperon_deg: Sequence[float]) -> pd.DataFrame:
    """Fig. 2.9: trim over every (α, flaperon) pair of the two grids (degrees) in the nominal morph state."""
    nom = model.aircraft.nominal
    a, fl = np.meshgrid(np.asarray(alpha_deg, dtype=float), np.asarray(flaperon_deg, dtype=float), indexing="ij")
    return trim_points(
        model,
        np.radians(a.ravel()),
        np.radians(fl.ravel()),
        np.radians(nom["incidence_deg"]),
        np.radians(nom["boom_deg"]),
        np.radians(nom["tail_incidence_deg"]),
    )


#: The trimmed parameters of a morphing schedule, in the order :func:`trim_points` takes them.
SCHEDULE_KEYS = ("alpha_deg", "flaperon_deg", "incidence_deg", "boom_deg", "tail_incidence_deg")


@dataclasses.dataclass(frozen=True)
class ManeuverSchedule:
    """A morphing schedule of Fig. 2.11: each parameter linear in s ∈ [0, 1] from ``(start, end)`` (degrees).

    A parameter left as None stays at the aircraft's nominal value (0 if it has none).
    """

    name: str
    alpha_deg: tuple[float, float]
    flaperon_deg: tuple[float, float] | None = None
    incidence_deg: tuple[float, float] | None = None
    boom_deg: tuple[float, float] | None = None
    tail_incidence_deg: tuple[float, float] | None = None


def maneuvers(model: AircraftModel, schedules: Sequence[ManeuverSchedule], n_steps: int) -> pd.DataFrame:
    """Figs 2.11–2.12: trim at ``n_steps`` points along each morphing schedule."""
    nom = model.aircraft.nominal
    frames = []
    s = np.linspace(0.0, 1.0, n_steps)
    for sched in schedules:
        values = {}
        for key in SCHEDULE_KEYS:
            pair = getattr(sched, key)
            start, stop = pair if pair is not None else [nom.get(key, 0.0)] * 2
            values[key] = np.radians(start + (stop - start) * s)
        frame = trim_points(model, *(values[k] for k in SCHEDULE_KEYS))
        frame.insert(0, "maneuver", sched.name)
        frame.insert(1, "s", s)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def optimum_alphas(sweep_frame: pd.DataFrame) -> dict[str, dict[str, float]]:
    """α of minimum thrust and of minimum power for each flaperon setting (trimmed points only)."""
    out = {}
    ok = sweep_frame[sweep_frame["status"] == TRIMMED]
    for flap, g in ok.groupby("flaperon_deg"):
        out[f"{flap:g}"] = {
            "alpha_min_thrust_deg": float(g.loc[g["thrust_N"].idxmin(), "alpha_deg"]),
            "alpha_min_power_deg": float(g.loc[g["power_W"].idxmin(), "alpha_deg"]),
            "min_thrust_to_weight": float(g["thrust_to_weight"].min()),
        }
    return out
