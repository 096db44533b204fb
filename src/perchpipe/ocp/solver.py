"""IPOPT through CasADi ``Opti``: the option sets of each problem, the solver record, a solve that never raises."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

#: IPOPT's return statuses counted as converged
SOLVED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")

#: options every problem shares: ``expand`` rewrites the MX graph (B-spline lookups inside a
#: mapped EOM) as one SX graph, which makes IPOPT's iterations 3-6x cheaper; IPOPT silent
_COMMON = {"expand": True, "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes"}
#: per problem family: iteration cap and tolerances
IPOPT_DEFAULTS: dict[str, dict[str, Any]] = {
    "point_mass_climb": {**_COMMON, "ipopt.max_iter": 1000, "ipopt.tol": 1e-9, "ipopt.acceptable_tol": 1e-7},
    "point_mass_dive": {**_COMMON, "ipopt.max_iter": 2000, "ipopt.tol": 1e-9},
    # adaptive μ (Nocedal, Wächter & Waltz 2009): on the aircraft's joint perch NLP it needs a
    # third to a tenth of monotone μ's iterations and found better optima (docs/decisions.md)
    "aircraft": {
        **_COMMON,
        "ipopt.max_iter": 3000,
        "ipopt.tol": 1e-8,
        "ipopt.acceptable_tol": 1e-6,
        "ipopt.mu_strategy": "adaptive",
    },
}

#: IPOPT options for a solve that starts from an optimum (a nested case's, or the same case's
#: on a coarser mesh): a small initial barrier parameter and bound push keep the start where it
#: is instead of pushing it 0.01 into the interior under μ = 0.1 (docs/decisions.md).
WARM_START_IPOPT_OPTIONS: dict[str, float] = {"ipopt.mu_init": 1e-4, "ipopt.bound_push": 1e-6, "ipopt.bound_frac": 1e-6}
#: A barrier start between IPOPT's defaults and the warm one, for a guess that is not a feasible
#: point (another c.g.'s optimum): it moves the iterates off the guess, but less far. No one
#: start wins every case, so a guess runs from this one and from the warm one (docs/decisions.md).
GUESS_IPOPT_OPTIONS: dict[str, float] = {"ipopt.mu_init": 1e-3, "ipopt.bound_push": 1e-4, "ipopt.bound_frac": 1e-4}


def ipopt_options(family: str, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The ``Opti.solver`` options of a problem family (:data:`IPOPT_DEFAULTS`) with ``overrides`` on top."""
    return {**IPOPT_DEFAULTS[family], **(overrides or {})}


@dataclass(frozen=True)
class SolverRecord:
    """What IPOPT did: status, iterations, wall time, largest constraint violation."""

    status: str
    iterations: int
    wall_time_s: float
    violation: float

    @property
    def ok(self) -> bool:
        return self.status in SOLVED


def _violation(opti: Any, value: Any) -> float:
    """max(lbg − g, g − ubg, 0) with ``value(expr)`` the evaluation of an expression."""
    g = np.array(value(opti.g), dtype=float).ravel()
    lbg, ubg = np.array(value(opti.lbg), dtype=float).ravel(), np.array(value(opti.ubg), dtype=float).ravel()
    return float(np.max(np.maximum(lbg - g, 0.0) + np.maximum(g - ubg, 0.0), initial=0.0))


def solve_opti(opti: Any) -> tuple[Any, SolverRecord]:
    """Solve a CasADi ``Opti`` without raising: a failed solve returns IPOPT's last iterate
    (``opti.debug``) and its status, with the violation max(lbg − g, g − ubg, 0)."""
    start = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError:
        sol = opti.debug
    wall = time.perf_counter() - start
    stats = opti.stats()
    violation = _violation(opti, sol.value)
    return sol, SolverRecord(
        str(stats.get("return_status", "unknown")), int(stats.get("iter_count", -1)), wall, violation
    )


def initial_point(opti: Any) -> tuple[float, float]:
    """(objective, constraint violation) at the current initial guess and parameter values, without solving."""
    at = opti.initial() + opti.value_parameters()
    violation = _violation(opti, lambda e: opti.value(e, at))
    return float(opti.value(opti.f, at)), violation
