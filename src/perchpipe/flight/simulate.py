"""3-DOF simulation of the commanded maneuvers (Ch. 2 §6; Figs 2.14–2.16).

:func:`simulate` integrates the equations of motion (2.5)–(2.10)
(:func:`perchpipe.flight.dynamics.body_rhs`) with ``scipy.integrate.solve_ivp`` (RK45 or
DOP853) under a command (:mod:`perchpipe.flight.command`), one call per piece of the command
between its breakpoints (window ends and trim knots), so the adaptive step never straddles a kink
of the command. It never raises on a numerical failure. The returned :class:`SimulationResult`
carries:

* a ``status``: ``completed``, ``failed``, ``diverged``, ``budget_exhausted`` or ``error``
  (the ``simulate`` stage, :mod:`perchpipe.stages.simulate`, adds ``invalid_command`` for a trim
  sequence with untrimmed points);
* the solver's message and ``nfev``, the right-hand sides the solver asked for;
* whether and when the state first left the aero database's range, from a ``solve_ivp`` event
  located on the dense output. Leaving means fuselage α outside the wing-body table or tail α
  outside the tail table, where the loads are linear extrapolations.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from perchpipe.aircraft.loads import AircraftModel, Controls, loads
from perchpipe.flight.command import CHANNELS, TrimSchedule
from perchpipe.flight.dynamics import body_rhs

FloatArray = NDArray[np.float64]
log = logging.getLogger(__name__)

METHODS = ("RK45", "DOP853")
COMPLETED, FAILED, DIVERGED, BUDGET, ERROR = "completed", "failed", "diverged", "budget_exhausted", "error"
INVALID = "invalid_command"  # the trim sequence cannot be commanded (written by the stage, never by simulate)


# ------------------------------------------------------------------------------------------
# the simulation
# ------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories on the output grid (SI units, radians) and the run's status.

    ``state`` columns are [u, w, q, θ, x, h]; ``controls`` maps each :class:`Controls` field to
    its history. ``alpha_tail_rad``, ``lift_N``, ``drag_N``, ``moment_Nm`` and ``in_database``
    are the model's loads at each sample (with the α̇ of the equations of motion there).
    """

    t_s: FloatArray
    state: FloatArray
    controls: Mapping[str, FloatArray]
    alpha_tail_rad: FloatArray
    lift_N: FloatArray
    drag_N: FloatArray
    moment_Nm: FloatArray
    in_database: NDArray[np.bool_]
    status: str
    message: str
    nfev: int
    method: str
    left_database: bool
    t_left_database_s: float | None
    t_reached_s: float
    t_final_s: float
    wall_time_s: float = 0.0
    integration_time_s: float = 0.0

    @property
    def success(self) -> bool:
        return self.status == COMPLETED

    u = property(lambda self: self.state[:, 0])
    w = property(lambda self: self.state[:, 1])
    q = property(lambda self: self.state[:, 2])
    theta = property(lambda self: self.state[:, 3])
    x = property(lambda self: self.state[:, 4])
    h = property(lambda self: self.state[:, 5])
    V = property(lambda self: np.hypot(self.state[:, 0], self.state[:, 1]))
    alpha = property(lambda self: np.arctan2(self.state[:, 1], self.state[:, 0]))
    gamma = property(lambda self: self.state[:, 3] - np.arctan2(self.state[:, 1], self.state[:, 0]))

    def frame(self) -> pd.DataFrame:
        """The time histories as the artifact's table (angles in degrees)."""
        out = {
            "t_s": self.t_s,
            "x_m": self.x,
            "h_m": self.h,
            "V_mps": self.V,
            "alpha_deg": np.degrees(self.alpha),
            "gamma_deg": np.degrees(self.gamma),
            "theta_deg": np.degrees(self.theta),
            "q_degps": np.degrees(self.q),
            "u_mps": self.u,
            "w_mps": self.w,
        }
        for name, col, deg in CHANNELS:
            out[col] = np.degrees(self.controls[name]) if deg else self.controls[name]
        out["boom_rate_degps"] = np.degrees(self.controls["boom_rate_radps"])
        out.update(
            {
                "alpha_tail_deg": np.degrees(self.alpha_tail_rad),
                "lift_N": self.lift_N,
                "drag_N": self.drag_N,
                "moment_Nm": self.moment_Nm,
                "in_database": self.in_database,
            }
        )
        return pd.DataFrame(out)

    def summary(self) -> dict[str, Any]:
        a = np.degrees(self.alpha)
        ok = len(self.t_s) > 0
        return {
            "status": self.status,
            "success": self.success,
            "message": self.message,
            "nfev": int(self.nfev),
            "method": self.method,
            "left_database": bool(self.left_database),
            "t_left_database_s": self.t_left_database_s,
            "t_reached_s": float(self.t_reached_s),
            "samples_outside_database": int(np.count_nonzero(~self.in_database)),
            "peak_alpha_deg": float(a.max()) if ok else None,
            "t_peak_alpha_s": float(self.t_s[int(np.argmax(a))]) if ok else None,
            "final_alpha_deg": float(a[-1]) if ok else None,
            "final_V_mps": float(self.V[-1]) if ok else None,
            "final_gamma_deg": float(np.degrees(self.gamma[-1])) if ok else None,
            "wall_time_s": float(self.wall_time_s),
            "integration_time_s": float(self.integration_time_s),
        }


class _Budget(Exception):
    pass


def _database_margin_deg(model: AircraftModel, y: FloatArray, dy: FloatArray, c: Controls) -> tuple[float, float]:
    """(signed distance in degrees of α and α_tail to the tables' ranges (< 0 outside), α_tail)."""
    u, w, q = float(y[0]), float(y[1]), float(y[2])
    V2 = u * u + w * w
    alpha = math.atan2(w, u)
    alpha_dot = (u * dy[1] - w * dy[0]) / V2
    ld = loads(model, math.sqrt(V2), alpha, q, alpha_dot, c)
    a, at = math.degrees(alpha), math.degrees(float(ld.alpha_tail_rad))
    lo, hi = model.bounds["alpha"]
    tlo, thi = model.bounds["alpha_tail"]
    return min(a - lo, hi - a, at - tlo, thi - at), float(ld.alpha_tail_rad)


def simulate(
    model: AircraftModel,
    schedule: Callable[..., Controls],
    x0: Sequence[float],
    t_final_s: float,
    *,
    method: str = "RK45",
    rtol: float = 1e-8,
    atol: float = 1e-8,
    max_step_s: float = math.inf,
    output_step_s: float = 0.05,
    max_nfev: int | None = None,
    min_speed_mps: float = 1.0,
    max_abs_alpha_deg: float = 90.0,
) -> SimulationResult:
    """Integrate the longitudinal EOM from ``x0`` = [u, w, q, θ, x, h] over [0, t_final_s].

    ``schedule(t)`` gives the controls; a :class:`TrimSchedule` also supplies its breakpoints
    (each piece between them is one ``solve_ivp`` call) and one-sided limits at them. The run
    stops early, with a status instead of an exception, when the solver fails (``failed``),
    the speed drops below ``min_speed_mps`` or |α| exceeds ``max_abs_alpha_deg``
    (``diverged``), more than ``max_nfev`` right-hand sides are needed (``budget_exhausted``),
    or the model raises (``error``). Leaving the database's range does not stop the run: it is
    flagged, with the first time it happens.
    """
    if method not in METHODS:
        raise ValueError(f"simulate: method {method!r} is not one of {METHODS}")
    if not (t_final_s > 0 and output_step_s > 0):
        raise ValueError(f"simulate: t_final_s ({t_final_s}) and output_step_s ({output_step_s}) must be positive")
    wall0 = time.perf_counter()
    m = model  # short name in the closures below
    n_out = int(math.floor(t_final_s / output_step_s + 1e-9))
    t_out = np.arange(n_out + 1) * output_step_s
    if t_out[-1] < t_final_s - 1e-9:
        t_out = np.append(t_out, t_final_s)
    sided = isinstance(schedule, TrimSchedule)
    cuts = sorted({0.0, float(t_final_s), *(b for b in getattr(schedule, "breakpoints", ()) if 0.0 < b < t_final_s)})

    counter = {"n": 0, "first_nonfinite": None}
    budget = {"t_stop": math.inf}
    piece = {"a": 0.0, "b": 0.0}
    cache: dict[str, Any] = {"key": None, "val": None}

    def controls_at(t: float) -> Controls:
        if not sided:
            return schedule(t)
        if t <= piece["a"]:
            return schedule(t, side=1)
        if t >= piece["b"]:
            return schedule(t, side=-1)
        return schedule(t)

    def rhs(t: float, y: FloatArray) -> FloatArray:
        key = (t, y.tobytes())
        if cache["key"] == key:
            return cache["val"]
        counter["n"] += 1
        if max_nfev is not None and counter["n"] > max_nfev and budget["t_stop"] == math.inf:
            budget["t_stop"] = float(t)
        dy = body_rhs(m, y, controls_at(t))
        if counter["first_nonfinite"] is None and not np.all(np.isfinite(dy)):
            counter["first_nonfinite"] = float(t)
        cache["key"], cache["val"] = key, dy
        return dy

    def ev_database(t: float, y: FloatArray) -> float:
        dy = rhs(t, y)
        if not np.all(np.isfinite(dy)):
            return 1.0
        return _database_margin_deg(m, y, dy, controls_at(t))[0]

    ev_database.direction = -1  # leaving the range
    ev_database.terminal = False

    def ev_diverged(t: float, y: FloatArray) -> float:
        V = math.hypot(y[0], y[1])
        return min(V - min_speed_mps, max_abs_alpha_deg - abs(math.degrees(math.atan2(y[1], y[0]))))

    ev_diverged.direction = -1
    ev_diverged.terminal = True

    def ev_budget(t: float, y: FloatArray) -> float:
        return 1.0 if budget["t_stop"] == math.inf else budget["t_stop"] - t

    ev_budget.direction = -1
    ev_budget.terminal = True

    ts: list[FloatArray] = []
    ys: list[FloatArray] = []
    leave_times: list[float] = []
    status, message, nfev = COMPLETED, "", 0
    integration_s = 0.0
    y = np.asarray(x0, dtype=float).copy()
    t_reached = 0.0
    piece["a"], piece["b"] = cuts[0], cuts[1] if len(cuts) > 1 else cuts[0]
    try:
        margin0 = _database_margin_deg(m, y, rhs(0.0, y), controls_at(0.0))[0]
    except Exception as exc:  # noqa: BLE001 - a model failure is a recorded status
        margin0, status, message = 1.0, ERROR, f"{type(exc).__name__} at t = 0: {exc}"
    if margin0 < 0:
        leave_times.append(0.0)
    if status == COMPLETED:
        ts.append(t_out[:1])
        ys.append(y[None, :])
    for a, b in zip(cuts[:-1], cuts[1:]):
        if status != COMPLETED:
            break
        piece["a"], piece["b"] = a, b
        cache["key"] = None
        wanted = t_out[(t_out > a) & (t_out <= b)]
        t_eval = wanted if wanted.size and wanted[-1] == b else np.append(wanted, b)  # b: the next piece's start
        t_int = time.perf_counter()
        try:
            sol = solve_ivp(
                rhs,
                (a, b),
                y,
                method=method,
                t_eval=t_eval,
                rtol=rtol,
                atol=atol,
                max_step=max_step_s,
                events=[ev_database, ev_diverged, ev_budget],
            )
        except Exception as exc:  # noqa: BLE001 - a model failure is a recorded status
            status, message = ERROR, f"{type(exc).__name__} in [{a:g}, {b:g}] s: {exc}"
            break
        integration_s += time.perf_counter() - t_int
        nfev += int(sol.nfev)
        sol_t = np.asarray(sol.t, dtype=float).ravel()
        sol_y = np.asarray(sol.y, dtype=float).reshape(y.size, sol_t.size)
        keep = np.isin(sol_t, wanted)
        ts.append(sol_t[keep])
        ys.append(sol_y.T[keep])
        t_reached = float(sol_t[-1]) if sol_t.size else a
        leave_times.extend(float(x) for x in sol.t_events[0])
        if sol.status == 0:
            y = sol_y[:, -1].copy()
            t_reached = b
        elif sol.status == -1:
            status, message = FAILED, f"solver failed after t = {t_reached:.6g} s: {sol.message}"
            if counter["first_nonfinite"] is not None:
                message += f" (non-finite derivatives from t = {counter['first_nonfinite']:.6g} s)"
        elif sol.t_events[2].size:
            t_reached = float(sol.t_events[2][0])
            status = BUDGET
            message = f"right-hand-side budget max_nfev = {max_nfev} exhausted at t = {t_reached:.6g} s"
        else:
            t_reached, ye = float(sol.t_events[1][0]), sol.y_events[1][0]
            status = DIVERGED
            message = (
                f"diverged at t = {t_reached:.6g} s: V = {math.hypot(ye[0], ye[1]):.4g} m/s, "
                f"α = {math.degrees(math.atan2(ye[1], ye[0])):.4g}° (limits V ≥ {min_speed_mps:g} m/s, "
                f"|α| ≤ {max_abs_alpha_deg:g}°)"
            )
    if status == COMPLETED:
        message = "integrated to t_final"
    t_all = np.concatenate(ts) if ts else np.zeros(0)
    y_all = np.concatenate(ys) if ys else np.zeros((0, 6))

    # Loads and controls on the output grid, with the α̇ of the equations of motion.
    ctrl = {name: np.empty(t_all.size) for name, _, _ in CHANNELS}
    ctrl["boom_rate_radps"] = np.empty(t_all.size)
    at, lift, drag, mom = (np.full(t_all.size, np.nan) for _ in range(4))
    inside = np.zeros(t_all.size, dtype=bool)
    for k, (tk, yk) in enumerate(zip(t_all, y_all)):
        c = schedule(tk)
        for name in ctrl:
            ctrl[name][k] = getattr(c, name)
        try:
            dy = body_rhs(m, yk, c)
            u, w = yk[0], yk[1]
            V2 = u * u + w * w
            ld = loads(m, math.sqrt(V2), math.atan2(w, u), yk[2], (u * dy[1] - w * dy[0]) / V2, c)
        except Exception:  # noqa: BLE001 - the run's status already says what went wrong
            continue
        at[k], lift[k], drag[k], mom[k] = (float(v) for v in (ld.alpha_tail_rad, ld.lift_N, ld.drag_N, ld.moment_cg_Nm))
        inside[k] = bool(ld.in_database)
    left = bool(leave_times) or bool(np.any(~inside))
    t_left = min(leave_times) if leave_times else (float(t_all[np.argmax(~inside)]) if np.any(~inside) else None)
    result = SimulationResult(
        t_all,
        y_all,
        ctrl,
        at,
        lift,
        drag,
        mom,
        inside,
        status,
        message,
        nfev,
        method,
        left,
        t_left,
        t_reached,
        float(t_final_s),
        time.perf_counter() - wall0,
        integration_s,
    )
    if left:
        log.warning(
            "simulation left the aero database's range at t = %.4g s (%d of %d samples outside)",
            t_left,
            int(np.count_nonzero(~inside)),
            inside.size,
        )
    return result


def empty_result(status: str, message: str, method: str, t_final_s: float) -> SimulationResult:
    """A run that never started (no samples): its status and the reason."""
    empty = np.zeros(0)
    controls = {name: empty for name, _, _ in CHANNELS} | {"boom_rate_radps": empty}
    return SimulationResult(
        empty,
        np.zeros((0, 6)),
        controls,
        empty,
        empty,
        empty,
        empty,
        np.zeros(0, dtype=bool),
        status,
        message,
        0,
        method,
        False,
        None,
        0.0,
        t_final_s,
    )
