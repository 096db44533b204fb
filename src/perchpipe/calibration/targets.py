"""The calibration targets (``resources/dissertation/calibration_targets.csv``) and their metrics.

Each row of the table is one published Chapter 2 statement: a ``number`` (fitted, with its sigma),
a ``qualitative`` statement (checked post hoc) or a ``record`` (shown, not judged: asked by the
issue, not stated by the text). Its ``metric`` names a function of :data:`METRICS`, which reads the
frames of one evaluation (:class:`Frames`: the trim sweep, the stability of the Fig. 2.10 sweep
and of the schedules' ends, the maneuver simulations' summaries) and returns a
:class:`MetricValue`. The metrics are written once here; the trim-based ones interpolate the grid
minimum with a parabola so that they move continuously with the parameters.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

__all__ = [
    "METRICS",
    "Frames",
    "MetricValue",
    "Target",
    "has_complex_root",
    "parabola_vertex",
    "read_targets",
    "verdict",
]

KINDS = ("number", "qualitative", "record")
TRIMMED = "trimmed"


@dataclasses.dataclass(frozen=True)
class Target:
    """One row of the target table (see the module doc); ``condition`` is parsed into ``where``."""

    id: str
    kind: str
    metric: str
    condition: str
    published: float
    published_min: float
    published_max: float
    sigma: float
    unit: str
    description: str
    source: str
    ocr_lines: str

    @classmethod
    def statement(cls, id: str, metric: str, condition: str, published: float = math.nan) -> Target:
        """A qualitative target outside the table (the reproduction report's claims use the same metrics)."""
        nan = math.nan
        return cls(id, "qualitative", metric, condition, published, nan, nan, nan, "", "", "", "")

    @property
    def where(self) -> tuple[str, str, str] | None:
        """(key, operator, value) of the condition ``key=value`` / ``key>value``, or None."""
        for op in ("=", ">"):
            if op in self.condition:
                key, value = self.condition.split(op, 1)
                return key.strip(), op, value.strip()
        return None

    @property
    def maneuver(self) -> str | None:
        w = self.where
        return w[2] if w and w[0] == "maneuver" else None


def _float(text: str) -> float:
    return float(text) if str(text).strip() else math.nan


def read_targets(path: str | Path) -> tuple[Target, ...]:
    """The target table; ValueError naming the row for an unknown kind or metric, or a number without sigma."""
    rows = list(csv.DictReader(Path(path).open(encoding="utf-8")))
    out = []
    for i, row in enumerate(rows, start=2):
        t = Target(
            id=row["id"],
            kind=row["kind"],
            metric=row["metric"],
            condition=row["condition"],
            published=_float(row["published"]),
            published_min=_float(row["published_min"]),
            published_max=_float(row["published_max"]),
            sigma=_float(row["sigma"]),
            unit=row["unit"],
            description=row["description"],
            source=row["source"],
            ocr_lines=row["ocr_lines"],
        )
        if t.kind not in KINDS:
            raise ValueError(f"{path}:{i}: target {t.id!r}: kind {t.kind!r} is not one of {KINDS}")
        if t.metric not in METRICS:
            raise ValueError(f"{path}:{i}: target {t.id!r}: unknown metric {t.metric!r} (have {sorted(METRICS)})")
        if t.kind == "number" and not (math.isfinite(t.published) and t.sigma > 0):
            raise ValueError(f"{path}:{i}: number target {t.id!r} needs a published value and a positive sigma")
        out.append(t)
    if len({t.id for t in out}) != len(out):
        raise ValueError(f"{path}: duplicate target ids")
    return tuple(out)


@dataclasses.dataclass(frozen=True)
class Frames:
    """What one evaluation computed: the trim sweep (``perchpipe.flight.trim.sweep``), the plants
    and eigenvalues (``perchpipe.flight.stability.analyse``) of the Fig. 2.10 sweep rows
    (``source == "sweep"``) and of the schedules' ends (``source == "maneuver"``), the
    simulations' summaries by maneuver (``SimulationResult.summary()``), the nominal flaperon."""

    sweep: pd.DataFrame
    plants: pd.DataFrame
    eigenvalues: pd.DataFrame
    simulations: Mapping[str, Mapping[str, Any]]
    nominal_flaperon_deg: float


@dataclasses.dataclass(frozen=True)
class MetricValue:
    """A metric's value (NaN if it cannot be computed), whether a qualitative statement holds
    (None for numbers and for what cannot be judged) and the evidence in words."""

    value: float
    holds: bool | None
    text: str


def parabola_vertex(x: np.ndarray, y: np.ndarray, *others: np.ndarray) -> tuple[float, ...]:
    """(x*, y(x*), other(x*) ...) of the parabola through the grid minimum of ``y`` and its two
    neighbours (the end triple if the minimum is at an end, x* then clamped to the grid's range).

    ``others`` are interpolated at x* by the parabola through the same three points, so a quantity
    read "at the minimum" moves continuously with the data instead of jumping from node to node.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    order = np.argsort(x)
    x, y = x[order], y[order]
    others = tuple(np.asarray(o, dtype=float)[order] for o in others)
    if x.size < 3:
        k = int(np.argmin(y))
        return (float(x[k]), float(y[k]), *(float(o[k]) for o in others))
    k = min(max(int(np.argmin(y)), 1), x.size - 2)
    xs = x[k - 1 : k + 2]
    a, b, _ = np.polyfit(xs, y[k - 1 : k + 2], 2)
    xv = float(np.clip(-b / (2.0 * a), x[0], x[-1])) if a > 0 else float(x[int(np.argmin(y))])
    return (xv, *(float(np.polyval(np.polyfit(xs, v[k - 1 : k + 2], 2), xv)) for v in (y, *others)))


def _sweep_at(frames: Frames, target: Target) -> dict[float, pd.DataFrame]:
    """Trimmed sweep rows by flaperon setting, filtered by the target's flaperon condition."""
    ok = frames.sweep[frames.sweep["status"] == TRIMMED]
    groups = {float(f): g.sort_values("alpha_deg") for f, g in ok.groupby("flaperon_deg")}
    w = target.where
    if w and w[0] == "flaperon_deg":
        if w[1] == ">":
            groups = {f: g for f, g in groups.items() if f > float(w[2])}
        else:
            want = frames.nominal_flaperon_deg if w[2] == "nominal" else float(w[2])
            groups = {f: g for f, g in groups.items() if math.isclose(f, want, abs_tol=1e-9)}
    return groups


def max_endurance_thrust_to_weight(frames: Frames, target: Target) -> MetricValue:
    """Trim T/W at the minimum-power α (parabola vertex) of the sweep at the target's flaperon."""
    groups = _sweep_at(frames, target)
    if not groups:
        return MetricValue(math.nan, None, f"no trimmed sweep point at {target.condition}")
    parts, vals = [], []
    for f, g in groups.items():
        a, _, tw = parabola_vertex(g["alpha_deg"], g["power_W"], g["thrust_to_weight"])
        vals.append(tw)
        parts.append(f"δa = {f:g}°: T/W {tw:.4f} at α = {a:.2f}° (minimum power)")
    return MetricValue(float(np.mean(vals)), None, "; ".join(parts))


def alpha_min_thrust_positive_flaperon(frames: Frames, target: Target) -> MetricValue:
    """α of least trim thrust (parabola vertex), mean over the flaperon settings of the condition."""
    groups = _sweep_at(frames, target)
    if not groups:
        return MetricValue(math.nan, None, f"no trimmed sweep point at {target.condition}")
    alphas = {f: parabola_vertex(g["alpha_deg"], g["thrust_N"])[0] for f, g in groups.items()}
    text = "; ".join(f"δa = {f:g}°: {a:.2f}°" for f, a in alphas.items())
    return MetricValue(float(np.mean(list(alphas.values()))), None, text)


def min_power_alpha_falls_with_flaperon(frames: Frames, target: Target) -> MetricValue:
    """Whether the minimum-power α (parabola vertex) falls strictly as the flaperon rises; value:
    the smallest fall between neighbouring settings (degrees, > 0 when it holds)."""
    groups = _sweep_at(frames, target)
    if len(groups) < 2:
        return MetricValue(math.nan, None, "fewer than two trimmed flaperon settings in the sweep")
    alphas = [(f, parabola_vertex(g["alpha_deg"], g["power_W"])[0]) for f, g in sorted(groups.items())]
    falls = [a0 - a1 for (_, a0), (_, a1) in zip(alphas, alphas[1:])]
    text = "minimum-power α " + ", ".join(f"{a:.2f}° at δa = {f:g}°" for f, a in alphas)
    return MetricValue(float(min(falls)), bool(min(falls) > 0), text)


def _fig_2_10(frames: Frames, target: Target) -> dict[float, pd.DataFrame]:
    """Eigenvalues of the trimmed sweep points at the target's flaperon, by trim α."""
    ev = frames.eigenvalues
    w = target.where
    flap = float(w[2]) if w and w[0] == "flaperon_deg" else 0.0
    s = ev[(ev["source"] == "sweep") & np.isclose(ev["flaperon_deg"].astype(float), flap) & (ev["status"] == TRIMMED)]
    s = s[s["mode"].notna()]
    return {float(a): g for a, g in s.groupby("alpha_deg")}


def has_complex_root(g: pd.DataFrame, mode: str) -> bool:
    """Whether ``mode`` has a complex root at this trim point (its eigenvalue rows ``g``)."""
    return bool(((g["mode"] == mode) & (g["imag_radps"].astype(float).abs() > 0)).any())


def two_complex_pairs_positive_alpha(frames: Frames, target: Target) -> MetricValue:
    """Fraction of the trimmed α > 0 points with complex short-period and phugoid pairs; holds
    above the published fraction (0.5: "most")."""
    pts = {a: g for a, g in _fig_2_10(frames, target).items() if a > 0}
    if not pts:
        return MetricValue(math.nan, None, f"no trimmed α > 0 in the sweep at {target.condition}")
    both = sorted(a for a, g in pts.items() if has_complex_root(g, "short_period") and has_complex_root(g, "phugoid"))
    frac = len(both) / len(pts)
    text = f"{len(both)} of {len(pts)} trimmed α > 0 points have both pairs"
    if both:
        text += f" (α = {both[0]:g} … {both[-1]:g}°)"
    threshold = target.published if math.isfinite(target.published) else 0.5
    return MetricValue(frac, bool(frac > threshold), text)


def short_period_median_zeta_positive_alpha(frames: Frames, target: Target) -> MetricValue:
    """Median short-period damping ratio (equivalent second order: > 1 for two real roots) over the
    trimmed α > 0 points of the Fig. 2.10 sweep: below 1 exactly when most of them oscillate, so it
    is the number form of "two complex pairs for most trim conditions" that a fit can move."""
    pl = frames.plants
    w = target.where
    flap = float(w[2]) if w and w[0] == "flaperon_deg" else 0.0
    g = pl[
        (pl["source"] == "sweep")
        & np.isclose(pl["flaperon_deg"].astype(float), flap)
        & (pl["status"] == TRIMMED)
        & (pl["alpha_deg"].astype(float) > 0)
    ]
    zeta = g["sp_zeta"].astype(float).to_numpy()
    zeta = zeta[np.isfinite(zeta)]
    if zeta.size == 0:
        return MetricValue(math.nan, None, f"no trimmed α > 0 in the sweep at {target.condition}")
    med = float(np.median(zeta))
    return MetricValue(
        med,
        None,
        f"median short-period ζ {med:.3f} over {zeta.size} trimmed α > 0 ({zeta.min():.3f} … {zeta.max():.3f})",
    )


def negative_alpha_no_oscillation(frames: Frames, target: Target) -> MetricValue:
    """Whether no trimmed α < 0 point has a complex short-period pair; value: how many do."""
    neg = {a: g for a, g in _fig_2_10(frames, target).items() if a < 0}
    if not neg:
        return MetricValue(math.nan, None, f"no trimmed α < 0 in the sweep at {target.condition}")
    osc = sorted(a for a, g in neg.items() if has_complex_root(g, "short_period"))
    return MetricValue(float(len(osc)), not osc, f"complex short-period pair at {len(osc)} of {len(neg)} α < 0")


def sp_less_stable_high_alpha(frames: Frames, target: Target) -> MetricValue:
    """Largest short-period-family real part at the highest trimmed α minus that at the lowest (> 0 holds)."""
    pts = _fig_2_10(frames, target)
    if not pts:
        return MetricValue(math.nan, None, f"no trimmed point in the sweep at {target.condition}")

    def least(g: pd.DataFrame) -> float:
        return float(g[g["family"] == "short_period"]["real_per_s"].astype(float).max())

    lo, hi = min(pts), max(pts)
    r_lo, r_hi = least(pts[lo]), least(pts[hi])
    text = f"least-stable short-period root {r_lo:.3g} /s at α = {lo:g}°, {r_hi:.3g} /s at α = {hi:g}°"
    return MetricValue(r_hi - r_lo, bool(r_hi > r_lo), text)


def _ends(frames: Frames, target: Target) -> tuple[pd.Series, pd.Series] | None:
    pl = frames.plants
    g = pl[(pl["maneuver"] == target.maneuver) & (pl["status"] == TRIMMED)]  # the sweep's rows have no maneuver
    g = g.sort_values("s")
    return (g.iloc[0], g.iloc[-1]) if len(g) >= 2 else None


def _falls(frames: Frames, target: Target, column: str, symbol: str) -> MetricValue:
    ends = _ends(frames, target)
    if ends is None:
        return MetricValue(math.nan, None, f"no trimmed schedule {target.maneuver!r} (config trim.maneuvers)")
    v0, v1 = float(ends[0][column]), float(ends[1][column])
    holds = bool(v1 < v0) if target.kind != "record" else None
    return MetricValue(v1 - v0, holds, f"{symbol} {v0:.3f} → {v1:.3f} from s = 0 to 1")


def sp_frequency_falls(frames: Frames, target: Target) -> MetricValue:
    """Short-period ω_n at s = 1 minus s = 0 along the target's schedule (< 0 holds)."""
    return _falls(frames, target, "sp_wn_radps", "ω_n")


def sp_damping_falls(frames: Frames, target: Target) -> MetricValue:
    """Short-period ζ at s = 1 minus s = 0 along the target's schedule (< 0 holds)."""
    return _falls(frames, target, "sp_zeta", "ζ")


def _simulation(frames: Frames, target: Target, key: str) -> MetricValue:
    s = frames.simulations.get(target.maneuver or "")
    if s is None:
        return MetricValue(math.nan, None, f"maneuver {target.maneuver!r} not simulated (config trim.maneuvers)")
    v = s.get(key)
    if v is None or not s.get("success"):
        return MetricValue(math.nan, None, f"{target.maneuver}: {s.get('status')}: {s.get('message')}")
    return MetricValue(float(v), None, f"{target.maneuver}: {key} {float(v):.3f}° ({s.get('status')})")


def peak_alpha(frames: Frames, target: Target) -> MetricValue:
    """Largest α of the target maneuver's simulation (on its output grid)."""
    return _simulation(frames, target, "peak_alpha_deg")


def final_alpha(frames: Frames, target: Target) -> MetricValue:
    """α at the end of the target maneuver's simulation."""
    return _simulation(frames, target, "final_alpha_deg")


METRICS: dict[str, Callable[[Frames, Target], MetricValue]] = {
    f.__name__: f
    for f in (
        max_endurance_thrust_to_weight,
        alpha_min_thrust_positive_flaperon,
        min_power_alpha_falls_with_flaperon,
        two_complex_pairs_positive_alpha,
        short_period_median_zeta_positive_alpha,
        negative_alpha_no_oscillation,
        sp_less_stable_high_alpha,
        sp_frequency_falls,
        sp_damping_falls,
        peak_alpha,
        final_alpha,
    )
}


def verdict(target: Target, value: MetricValue) -> str:
    """``pass`` / ``fail`` / ``not computed`` / ``recorded``: a number passes within one sigma of its
    published value or range (the sigmas are the reproduction report's tolerances for the same
    numbers, so the two verdicts agree), a statement when it holds."""
    if target.kind == "record":
        return "recorded"
    if not math.isfinite(value.value) and value.holds is None:
        return "not computed"
    if target.kind == "number":
        if math.isfinite(target.published_min) and math.isfinite(target.published_max):
            ok = target.published_min - target.sigma <= value.value <= target.published_max + target.sigma
        else:
            ok = abs(value.value - target.published) <= target.sigma
        return "pass" if ok else "fail"
    return "pass" if value.holds else "fail"
