"""The calibration fit: bounded least squares on the number targets, the qualitative ones checked after.

The residual of a number target is (metric − published)/sigma (sigma from the target table; for a
published range the distance outside it over sigma). :func:`scipy.optimize.least_squares` minimises
their robust sum (method ``trf``, Cauchy loss ½Σ log(1 + r²), ``f_scale`` 1: quadratic within a
sigma, logarithmic beyond, so that a target the stand-in cannot reach does not drag every parameter
to a bound chasing it; the plain ½Σr² is reported beside it) over the bounds of
``calibration.parameters``.
The optimiser's variables are u = 1 + (x − lower)/(upper − lower) ∈ [1, 2], so the relative
finite-difference step ``diff_step`` (scipy takes u · diff_step) is 0.1-0.2 % of each bound's width,
never zero for a parameter that starts at 0, and well above the integrator's noise. A metric that cannot be
computed (an untrimmed sweep, a diverged run) gives a large finite residual instead of NaN. The
simulations run at ``fit_rtol`` and on a coarser output grid (``fit_output_step_s``, where the
peak α is sampled) during the fit; the end point is evaluated again at the study's
tolerances, and those are the numbers reported.

The cost is rugged (the maneuvers' α peaks move non-monotonically with the static margin), so the
fit is a multi-start: from the aircraft file's values and from ``starts`` points of the
(unscrambled, hence seedless and reproducible) Sobol sequence over the bounds, each a local
least-squares fit, run ``workers`` at a time in forked processes; the least robust cost wins (ties:
the earlier start), and every local optimum is returned to be recorded.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import multiprocessing
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from perchpipe.calibration.evaluate import Evaluation, Evaluator
from perchpipe.calibration.keys import check_keys, get

__all__ = ["FitResult", "FitSettings", "Parameter", "fit", "residual", "residuals"]

_log = logging.getLogger(__name__)

#: residual of a metric that could not be computed (in sigmas)
MISSING_RESIDUAL = 100.0


@dataclasses.dataclass(frozen=True)
class Parameter:
    """A fitted aircraft-file key and its bounds."""

    key: str
    lower: float
    upper: float


@dataclasses.dataclass(frozen=True)
class FitSettings:
    """``config["calibration"]``: whether to fit, the parameters, the optimiser's settings."""

    enabled: bool
    parameters: tuple[Parameter, ...]
    max_nfev: int
    diff_step: float
    ftol: float
    xtol: float
    fit_rtol: float
    fit_output_step_s: float
    starts: int = 0  # Sobol starts besides the aircraft file's values
    workers: int = 1  # local fits run at once (the rule's threads)

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> FitSettings:
        params = tuple(Parameter(str(p["key"]), float(p["lower"]), float(p["upper"])) for p in cfg["parameters"])
        bad = [p.key for p in params if not p.lower < p.upper]
        if bad:
            raise ValueError(f"config calibration.parameters: lower must be below upper for {bad}")
        return cls(
            enabled=bool(cfg["enabled"]),
            parameters=params,
            max_nfev=int(cfg["max_nfev"]),
            diff_step=float(cfg["diff_step"]),
            ftol=float(cfg["ftol"]),
            xtol=float(cfg["xtol"]),
            fit_rtol=float(cfg["fit_rtol"]),
            fit_output_step_s=float(cfg["fit_output_step_s"]),
            starts=int(cfg["starts"]),
        )


@dataclasses.dataclass(frozen=True)
class FitResult:
    """The fit's outcome: per parameter the initial and fitted value and whether it sits on a
    bound; the optimiser's status, message, nfev (residual vectors, Jacobian ones not counted),
    the evaluations in all, the final cost ½Σr² at the study's tolerances, the timings; the
    evaluations before (initial values) and after (fitted values), both at the study's tolerances."""

    parameters: tuple[Parameter, ...]
    initial: tuple[float, ...]
    fitted: tuple[float, ...]
    at_bound: tuple[str, ...]
    status: int
    message: str
    nfev: int
    evaluations: int
    cost_initial: float
    cost: float
    seconds_per_evaluation: float
    fit_seconds: float
    uncalibrated: Evaluation
    calibrated: Evaluation
    local_optima: tuple[Mapping[str, Any], ...] = ()


def residual(value: float, target: Any) -> float:
    """(metric − published)/sigma; for a published range, the distance outside it over sigma (0 inside:
    the text gives no preference within "around 3-4 degrees")."""
    if not math.isfinite(value):
        return MISSING_RESIDUAL
    lo, hi = target.published_min, target.published_max
    if math.isfinite(lo) and math.isfinite(hi):
        return (min(value - lo, 0.0) + max(value - hi, 0.0)) / target.sigma
    return (value - target.published) / target.sigma


def residuals(evaluation: Evaluation, targets: Sequence[Any]) -> np.ndarray:
    """:func:`residual` of every number target, in the table's order."""
    return np.asarray([residual(evaluation.metrics[t.id].value, t) for t in targets], dtype=float)


def _bound_side(value: float, p: Parameter) -> str:
    tol = 1e-3 * (p.upper - p.lower)
    return "lower" if value - p.lower <= tol else "upper" if p.upper - value <= tol else ""


def fit(evaluator: Evaluator, settings: FitSettings) -> FitResult:
    """Fit ``settings.parameters`` to the evaluator's number targets (or, disabled, evaluate the
    initial values only: fitted = initial). Raises ValueError naming a key that may not be fitted
    or an initial value outside its bounds."""
    params = settings.parameters
    problems = check_keys([p.key for p in params], evaluator.aircraft)
    x0 = np.array([float(get(evaluator.aircraft, p.key)) for p in params]) if not problems else np.zeros(0)
    for p, x in zip(params, x0):
        if not p.lower <= x <= p.upper:
            problems.append(
                f"config calibration.parameters: {p.key} = {x:g} (aircraft file) is outside [{p.lower:g}, {p.upper:g}]"
            )
    if problems:
        raise ValueError("\n".join(problems))
    numbers = [t for t in evaluator.targets if t.kind == "number"]
    keys = [p.key for p in params]
    check = evaluator.check_model(dict(zip(keys, x0)))
    if check > 1e-9:
        raise RuntimeError(f"calibration: the reused model differs from AircraftModel.build by {check:.3g} (relative)")
    start = time.perf_counter()
    before = evaluator.evaluate(dict(zip(keys, x0)))
    cost0 = 0.5 * float(np.sum(residuals(before, numbers) ** 2))
    _log.info("uncalibrated: cost %.6g, %.2f s at the study's tolerances", cost0, before.seconds)
    if not settings.enabled or not params:
        sides = tuple(_bound_side(x, p) for x, p in zip(x0, params))
        message = "calibration disabled: fitted = initial"
        return FitResult(
            params, tuple(x0), tuple(x0), sides, 0, message, 0, 1, cost0, cost0, before.seconds, 0.0, before, before
        )
    lower, upper = np.array([p.lower for p in params]), np.array([p.upper for p in params])
    design = qmc.Sobol(len(params), scramble=False).random(settings.starts + 1)[1:] if settings.starts else []
    starts = [x0, *(lower + u * (upper - lower) for u in design)]
    global _JOB
    _JOB = (evaluator, settings, numbers, keys, lower, upper)
    if settings.workers > 1 and len(starts) > 1:
        with multiprocessing.get_context("fork").Pool(min(settings.workers, len(starts))) as pool:
            local = pool.map(_local_fit, list(enumerate(starts)))
    else:
        local = [_local_fit(item) for item in enumerate(starts)]
    _JOB = None
    best = min(local, key=lambda r: (r["robust_cost"], r["start"]))
    opt_x, times = np.asarray(best["x"], dtype=float), [t for r in local for t in r["times"]]
    fit_s = time.perf_counter() - start
    after = evaluator.evaluate(dict(zip(keys, opt_x)))
    cost = 0.5 * float(np.sum(residuals(after, numbers) ** 2))
    per = float(np.mean(times)) if times else math.nan
    _log.info(
        "fit: status %d (%s), nfev %d, %d evaluations, %.1f s (%.2f s each); cost %.6g -> %.6g (study's tolerances)",
        *(best["status"], best["message"], best["nfev"], len(times), fit_s, per, cost0, cost),
    )
    optima = tuple({k: v for k, v in r.items() if k != "times"} for r in local)
    for r in optima:
        _log.info(
            "start %d %s -> %s: robust cost %.6g, status %d, nfev %d",
            *(r["start"], r["x0"], r["x"], r["robust_cost"], r["status"], r["nfev"]),
        )
    return FitResult(
        params,
        tuple(float(v) for v in x0),
        tuple(float(v) for v in opt_x),
        tuple(_bound_side(float(x), p) for x, p in zip(opt_x, params)),
        int(best["status"]),
        str(best["message"]),
        int(best["nfev"]),
        len(times),
        cost0,
        cost,
        per,
        fit_s,
        before,
        after,
        optima,
    )


#: the job of the local fits: (evaluator, settings, number targets, keys, lower, upper), set by
#: :func:`fit` before the forked workers start (they inherit it: the evaluator is built once)
_JOB: Any = None


def robust_cost(r: np.ndarray) -> float:
    """½Σ log(1 + r²): the Cauchy cost the local fits minimise (``loss="cauchy"``, ``f_scale`` 1)."""
    return 0.5 * float(np.sum(np.log1p(np.asarray(r, dtype=float) ** 2)))


def _local_fit(item: tuple[int, np.ndarray]) -> dict[str, Any]:
    """One local least-squares fit from ``item = (start index, x0)`` (see the module doc)."""
    index, x0 = item
    evaluator, settings, numbers, keys, lower, upper = _JOB
    width = upper - lower
    times: list[float] = []

    def to_x(u: np.ndarray) -> np.ndarray:
        return np.clip(lower + (u - 1.0) * width, lower, upper)

    def fun(u: np.ndarray) -> np.ndarray:
        x = to_x(u)
        ev = evaluator.evaluate(dict(zip(keys, x)), rtol=settings.fit_rtol, output_step_s=settings.fit_output_step_s)
        times.append(ev.seconds)
        r = residuals(ev, numbers)
        _log.info(
            "start %d, evaluation %d: %s -> cost %.6g (%.2f s)",
            index,
            len(times),
            {k: round(float(v), 6) for k, v in zip(keys, x)},
            0.5 * r @ r,
            ev.seconds,
        )
        return r

    opt = least_squares(
        fun,
        1.0 + (np.asarray(x0, dtype=float) - lower) / width,
        bounds=(np.ones_like(lower), 2.0 * np.ones_like(lower)),
        diff_step=settings.diff_step,
        max_nfev=settings.max_nfev,
        ftol=settings.ftol,
        xtol=settings.xtol,
        gtol=None,
        loss="cauchy",
        f_scale=1.0,
        method="trf",
    )
    x = to_x(opt.x)
    return {
        "start": int(index),
        "x0": [float(v) for v in x0],
        "x": [float(v) for v in x],
        "robust_cost": robust_cost(opt.fun),
        "cost": 0.5 * float(opt.fun @ opt.fun),
        "status": int(opt.status),
        "message": str(opt.message),
        "nfev": int(opt.nfev),
        "times": times,
    }
