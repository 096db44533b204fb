"""The robust point-mass climb: a scan of start speeds V0 with cold, warm and neighbouring starts.

J(V0) is flat and multimodal (Section 3.4), so V0 is swept rather than freed. :func:`climb_nested`
chains nested problems (α_max or T/W non-decreasing) so the undershoot is monotone by construction.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any, NamedTuple

import numpy as np

from perchpipe.ocp.point_mass import (
    ALPHA,
    THRUST,
    ClimbNLP,
    ClimbProblem,
    H,
    TrajectoryResult,
    V,
    X,
    cold_guesses,
    collocation_result,
    init_from,
)
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings

#: Columns of the J(V0) table of :func:`climb_best` (one row per start speed).
SCAN_COLUMNS = (
    "V0",
    "undershoot",
    "objective",
    "status",
    "success",
    "t_final",
    "iterations",
    "wall_time_s",
    "constraint_violation",
    "winner",
    "n_candidates",
)
#: Largest constraint violation of a warm start that is kept as a candidate without re-solving.
FEASIBLE_TOL = 1e-7


class ClimbScan(NamedTuple):
    """Result of :func:`climb_best`: the best optimum over the V0 scan, the J(V0) table and the
    best successful optimum at each V0 (the warm starts of a more capable problem)."""

    best: TrajectoryResult
    rows: list[dict[str, Any]]
    optima: dict[float, TrajectoryResult]


def problem_label(problem: ClimbProblem) -> str:
    return f"alpha_max={np.degrees(problem.alpha_max_rad):g}deg,T/W={problem.thrust_max:g}"


def _start_speed(result: TrajectoryResult) -> float:
    return float(result.states[0, V])


def _run_from_result(w: TrajectoryResult, nlp: ClimbNLP, objective: float, violation: float) -> dict[str, Any]:
    """A feasible warm start on the same mesh as a run dict of ``nlp`` (no solve: its own values)."""
    N = nlp.N
    Z, Zm = w.states[0::2].T.copy(), w.states[1::2].T.copy()
    Z[[X, H]] -= w.states[0, [X, H], None]
    Zm[[X, H]] -= w.states[0, [X, H], None]
    W = w.controls[0::2, [ALPHA, THRUST]].T.copy()
    return {
        "status": w.status,
        "iterations": 0,
        "wall": 0.0,
        "violation": violation,
        "X": Z,
        "Xm": Zm,
        "W": W,
        "tf": w.t_final,
        "Vf": nlp.problem.Vf,
        "penalty": objective - float(Z[H, N]),
        "ok": True,
    }


def climb_best(
    problem: ClimbProblem,
    V0_values: Sequence[float],
    transcription: TranscriptionSettings,
    solver: SolverSettings,
    warm_starts: Sequence[TrajectoryResult] = (),
) -> ClimbScan:
    """Robust point-mass climb over a scan of start speeds.

    One climb NLP (V0 a parameter) is built once and, at every V0 of ``V0_values``, solved from

    * the first ``solver.n_starts`` cold feedback-law guesses (labels ``cold:hold``,
      ``cold:switch30``, ``cold:switch50``);
    * every warm start whose start speed is that V0 (``warm:<its problem>``), typically the
      optimum of a *nested*, less capable problem on the same mesh: a feasible point of this
      one. If it is feasible here (violation ≤ :data:`FEASIBLE_TOL`) it is also kept as it is
      (``warm:<its problem>:as-is``), so the result is never worse than the nested optimum;
    * with ``solver.neighbours``, the optimum of the neighbouring V0 when that one is lower
      (``neighbour:V0=…``; one forward then one backward sweep, so a better basin propagates).

    At each V0 the successful candidate with the least undershoot (eq. (3.9); the smoothing
    penalty only regularises) is kept. Returns the best over the scan, the table (columns
    :data:`SCAN_COLUMNS`, in scan order) and the per-V0 optima. Deterministic. Never raises on a
    failed solve; if no V0 converges, ``best`` is the candidate of least constraint violation.
    """
    V0s = [float(v) for v in V0_values]
    if not V0s:
        raise ValueError("climb_best: V0_values is empty")
    if len(set(V0s)) != len(V0s):
        raise ValueError(f"climb_best: repeated start speeds in {V0s}")
    if min(V0s) <= problem.Vf:
        raise ValueError(f"climb_best: start speeds {V0s} must exceed the final speed {problem.Vf}")
    warm_at: dict[float, list[TrajectoryResult]] = {V0: [] for V0 in V0s}
    for w in warm_starts:
        match = [V0 for V0 in V0s if np.isclose(_start_speed(w), V0, rtol=0.0, atol=1e-9)]
        if not match:
            raise ValueError(f"climb_best: warm start with V0 = {_start_speed(w):g} matches no start speed of {V0s}")
        warm_at[match[0]].append(w)
    start = time.perf_counter()
    nlp = ClimbNLP(problem, transcription, solver)
    build = time.perf_counter() - start
    label = problem_label(problem)
    # per V0: every candidate as (winner label, run dict); a run dict is ClimbNLP.solve's
    cands: dict[float, list[tuple[str, dict[str, Any]]]] = {V0: [] for V0 in V0s}
    best_run: dict[float, tuple[str, dict[str, Any]] | None] = {}

    def run(V0: float, name: str, init: tuple[Any, ...]) -> dict[str, Any]:
        nlp.set_initial(*init)
        r = nlp.solve(problem.Vf, V0)
        cands[V0].append((name, r))
        return r

    def pick(V0: float) -> tuple[str, dict[str, Any]] | None:
        ok = [c for c in cands[V0] if c[1]["ok"]]
        return min(ok, key=lambda c: (c[1]["X"][H, -1], c[1]["penalty"])) if ok else None

    for V0 in V0s:
        p = replace(problem, V0=V0)
        for name, *init in cold_guesses(p, p.Vf, n_laws=solver.n_starts):
            run(V0, f"cold:{name}", tuple(init))
        for w in warm_at[V0]:
            wl = w.extra.get("problem", "?")
            init = init_from(w)
            nlp.set_initial(*init)
            objective, violation = nlp.initial_point(problem.Vf, V0)
            in_bounds = np.all(np.abs(w.controls[:, ALPHA]) <= problem.alpha_max_rad + FEASIBLE_TOL) and np.all(
                w.controls[:, THRUST] <= problem.thrust_max + FEASIBLE_TOL
            )
            same_mesh = (
                w.method == "collocation"
                and w.extra.get("n_intervals") == nlp.N
                and w.extra.get("mesh_grading") == nlp.grading
                and w.states.shape[0] == 2 * nlp.N + 1
            )
            if w.success and same_mesh and in_bounds and violation <= FEASIBLE_TOL:  # feasible here: kept as it is
                cands[V0].append((f"warm:{wl}:as-is", _run_from_result(w, nlp, objective, violation)))
            run(V0, f"warm:{wl}", init)
        best_run[V0] = pick(V0)
    if solver.neighbours and len(V0s) > 1:
        order = sorted(V0s)
        for sweep in (order, order[::-1]):
            for prev, V0 in zip(sweep[:-1], sweep[1:]):
                bp, b = best_run[prev], best_run[V0]
                if bp is not None and (b is None or bp[1]["X"][H, -1] < b[1]["X"][H, -1]):
                    g = collocation_result(nlp, bp[1], [bp[1]], wall=0.0, build=0.0)
                    run(V0, f"neighbour:V0={prev:g}", init_from(g))
                    best_run[V0] = pick(V0)
    optima: dict[float, TrajectoryResult] = {}
    rows: list[dict[str, Any]] = []
    for V0 in V0s:
        c = best_run[V0] or min(cands[V0], key=lambda c: c[1]["violation"])
        runs = [r for _, r in cands[V0]]
        res = collocation_result(
            nlp,
            c[1],
            runs,
            wall=float(sum(r["wall"] for r in runs)),
            build=build,
            extra={"problem": label, "winner": c[0], "V0": V0},
        )
        res = replace(res, success=best_run[V0] is not None)
        if res.success:
            optima[V0] = res
        rows.append(
            {
                "V0": V0,
                "undershoot": res.undershoot,
                "objective": res.extra["objective"],
                "status": res.status,
                "success": res.success,
                "t_final": res.t_final,
                "iterations": res.iterations,
                "wall_time_s": res.wall_time_s,
                "constraint_violation": res.constraint_violation,
                "winner": c[0],
                "n_candidates": len(runs),
            }
        )
        cands[V0] = [(n, r) for n, r in cands[V0] if r is c[1]]  # free the losers
    ok_rows = [r for r in rows if r["success"]]
    if ok_rows:
        best = optima[min(ok_rows, key=lambda r: r["undershoot"])["V0"]]
    else:
        V0 = min(rows, key=lambda r: r["constraint_violation"])["V0"]
        c = min(cands[V0], key=lambda c: c[1]["violation"])
        best = collocation_result(
            nlp, c[1], [c[1]], wall=0.0, build=build, extra={"problem": label, "winner": c[0], "V0": V0}
        )
    best = replace(
        best,
        wall_time_s=time.perf_counter() - start,
        extra={**best.extra, "scan_wall_time_s": time.perf_counter() - start},
    )
    return ClimbScan(best, rows, optima)


def climb_nested(
    problems: Sequence[ClimbProblem],
    V0_values: Sequence[float],
    transcription: TranscriptionSettings,
    solver: SolverSettings,
    warm_starts: Sequence[TrajectoryResult] = (),
) -> list[ClimbScan]:
    """:func:`climb_best` on nested problems, least capable first, each fed the optima of the one before.

    ``problems`` must share aero, V_f and final-pitch bounds, with α_max and T_max
    non-decreasing (then every feasible trajectory of a problem is feasible for the next:
    larger α_max or T/W cannot increase the undershoot). Each level is warm-started from the
    previous level's per-V0 optima, kept as candidates when feasible, so the scan optima are
    monotone (non-increasing undershoot) by construction. ``warm_starts`` go to the first
    level only. Returns one scan per level.
    """
    problems = list(problems)
    if not problems:
        raise ValueError("climb_nested: no problems")
    for a, b in zip(problems[:-1], problems[1:]):
        same = a.aero == b.aero and a.Vf == b.Vf and a.final_pitch_rad == b.final_pitch_rad
        if not same or b.alpha_max_rad < a.alpha_max_rad or b.thrust_max < a.thrust_max:
            raise ValueError(
                f"climb_nested: {problem_label(b)} does not contain {problem_label(a)} "
                "(same aero, V_f and pitch bounds, α_max and T_max non-decreasing required)"
            )
    warm = list(warm_starts)
    scans: list[ClimbScan] = []
    for p in problems:
        scan = climb_best(p, V0_values, transcription, solver, warm_starts=warm)
        scans.append(scan)
        warm = list(scan.optima.values())
    return scans


def undershoot_vs_start_speed(
    problem: ClimbProblem, V0_values: Sequence[float], transcription: TranscriptionSettings, solver: SolverSettings
) -> list[dict[str, Any]]:
    """Table of the optimal climb undershoot J(V0): the rows of :func:`climb_best` (columns :data:`SCAN_COLUMNS`)."""
    return climb_best(problem, V0_values, transcription, solver).rows
