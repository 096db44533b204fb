"""Chapter 2 claims: evaluators of the trim, stability and maneuver claims (Figs 2.9-2.16)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pandas as pd

from perchpipe.calibration import targets as metrics
from perchpipe.report.reproduction.inputs import Artifact, ReportInputs
from perchpipe.report.reproduction.names import MANEUVERS
from perchpipe.report.reproduction.references import Claim
from perchpipe.report.reproduction.verdicts import Outcome, evaluator, fmt

__all__ = ["fig_2_10_flaperon", "gamma_swing", "no_fig_2_10", "trimmed_rows"]


def trimmed_rows(frame: pd.DataFrame) -> pd.DataFrame:
    """Rows of a trim frame that trimmed."""
    return frame[frame["status"] == "trimmed"]


def _schedule(inputs: ReportInputs, maneuver: str) -> pd.DataFrame | None:
    """The trim schedule of ``maneuver`` by s, or None if it has fewer than two points."""
    m = inputs.artifact("trim_maneuvers").frame
    g = m[m["maneuver"] == maneuver].sort_values("s")
    return g if len(g) >= 2 else None


def _both_schedules(inputs: ReportInputs) -> tuple[pd.DataFrame, pd.DataFrame] | str:
    """The two dissertation maneuvers' schedules, or the reason one is missing."""
    out = {name: _schedule(inputs, name) for name in MANEUVERS}
    missing = [n for n, g in out.items() if g is None]
    if missing:
        return f"config trim.maneuvers has no {', '.join(missing)}"
    return out[MANEUVERS[0]], out[MANEUVERS[1]]  # type: ignore[return-value]


@evaluator("fig_2_9.speed_falls")
def _speed_falls(inputs: ReportInputs, claim: Claim) -> Outcome:
    sw = trimmed_rows(inputs.artifact("trim_sweep").frame)
    parts, holds = [], True
    for flap, g in sw.groupby("flaperon_deg"):
        g = g.sort_values("alpha_deg")
        v = g["V_mps"].to_numpy(float)
        holds &= bool(np.all(np.diff(v) <= 0))
        parts.append(f"δa = {flap:g}°: {fmt(v[0], 3)} → {fmt(v[-1], 3)} m/s")
    if not parts:
        return Outcome(None, "no trimmed point in the sweep")
    return Outcome(holds, "; ".join(parts))


@evaluator("fig_2_9.more_elevator")
def _more_elevator(inputs: ReportInputs, claim: Claim) -> Outcome:
    sw = trimmed_rows(inputs.artifact("trim_sweep").frame)
    parts, holds = [], True
    for flap, g in sw.groupby("flaperon_deg"):
        g = g.sort_values("alpha_deg")
        lo, hi = g.iloc[0], g.iloc[-1]
        holds &= abs(float(hi["elevator_deg"])) > abs(float(lo["elevator_deg"]))
        parts.append(
            f"δa = {flap:g}°: δe {float(lo['elevator_deg']):+.2f}° at α = {float(lo['alpha_deg']):g}°, "
            f"{float(hi['elevator_deg']):+.2f}° at α = {float(hi['alpha_deg']):g}°"
        )
    if not parts:
        return Outcome(None, "no trimmed point in the sweep")
    return Outcome(holds, "; ".join(parts))


def fig_2_10_flaperon(inputs: ReportInputs) -> float:
    """Flaperon setting of Fig. 2.10's sweep (published.csv row fig_2_10.flaperon_deg)."""
    return float(inputs.reference.value("fig_2_10.flaperon_deg").value or 0.0)


def _fig_2_10_points(inputs: ReportInputs) -> dict[float, pd.DataFrame] | None:
    """Eigenvalues of the trimmed sweep points at Fig. 2.10's flaperon setting, by trim α."""
    ev = inputs.artifact("eigenvalues").frame
    flap = fig_2_10_flaperon(inputs)
    s = ev[(ev["source"] == "sweep") & np.isclose(ev["flaperon_deg"].astype(float), flap) & (ev["status"] == "trimmed")]
    s = s[s["mode"].notna()]
    if s.empty:
        return None
    return {float(a): g for a, g in s.groupby("alpha_deg")}


_complex = metrics.has_complex_root  # one test of a complex root, shared with the calibration's metrics


def _frames(inputs: ReportInputs) -> metrics.Frames:
    """The stability artifacts as the calibration's metric frames (the metrics are written once, there)."""
    ev, pl = inputs.artifact("eigenvalues").frame, inputs.artifact("plants").frame
    return metrics.Frames(pd.DataFrame(), pl, ev, {}, 0.0)


def _oscillatory(pts: Mapping[float, pd.DataFrame]) -> str:
    """Where the short period of the Fig. 2.10 sweep is oscillatory, in words."""
    osc = sorted(a for a, g in pts.items() if _complex(g, "short_period"))
    if not osc:
        return "the short period has two real roots at every trimmed α"
    if len(osc) == len(pts):
        return "the short period is oscillatory at every trimmed α"
    where = f"α ≤ {osc[-1]:g}°" if osc == sorted(pts)[: len(osc)] else f"α = {', '.join(f'{a:g}' for a in osc)}°"
    return f"the short period is oscillatory only at {where} and splits into two real roots elsewhere"


def no_fig_2_10(inputs: ReportInputs) -> str:
    """Why the Fig. 2.10 rows are not computed: the sweep has no trimmed point at its flaperon."""
    return f"config trim.sweep.flaperon_deg has no trimmed {fig_2_10_flaperon(inputs):g}° setting (Fig. 2.10's)"


@evaluator("fig_2_10.two_complex_pairs")
def _two_complex_pairs(inputs: ReportInputs, claim: Claim) -> Outcome:
    pts = _fig_2_10_points(inputs)
    if pts is None:
        return Outcome(None, no_fig_2_10(inputs))
    both = [a for a, g in pts.items() if _complex(g, "short_period") and _complex(g, "phugoid")]
    frac = len(both) / len(pts)
    alphas = sorted(pts)
    evidence = (
        f"{len(both)} of {len(pts)} trimmed points (α = {alphas[0]:g} … {alphas[-1]:g}°, δa = "
        f"{fig_2_10_flaperon(inputs):g}°) have both pairs ({frac:.0%})"
    )
    reason = _oscillatory(pts) + " (docs/decisions.md, stability)"
    return Outcome(frac > (claim.threshold or 0.0), evidence, reason)


@evaluator("fig_2_10.sp_less_stable_high_alpha")
def _sp_less_stable(inputs: ReportInputs, claim: Claim) -> Outcome:
    pts = _fig_2_10_points(inputs)
    if pts is None:
        return Outcome(None, no_fig_2_10(inputs))

    target = metrics.Target.statement(
        claim.id, "sp_less_stable_high_alpha", f"flaperon_deg={fig_2_10_flaperon(inputs)}"
    )
    m = metrics.sp_less_stable_high_alpha(_frames(inputs), target)
    return Outcome(m.holds, m.text)


def _damping_by_sign(inputs: ReportInputs) -> str:
    """The median short-period ζ of the Fig. 2.10 sweep below and above α = 0, in words."""
    pl = inputs.artifact("plants").frame
    if not {"source", "flaperon_deg", "alpha_deg"} <= set(pl.columns):
        return ""
    sweep = trimmed_rows(pl[(pl["source"] == "sweep") & np.isclose(pl["flaperon_deg"], fig_2_10_flaperon(inputs))])
    below, above = (float(sweep[m]["sp_zeta"].median()) for m in (sweep["alpha_deg"] < 0, sweep["alpha_deg"] > 0))
    return f"our short-period damping falls toward negative α (median ζ {below:.2f} at α < 0, {above:.2f} at α > 0),"


@evaluator("fig_2_10.negative_alpha_no_oscillation")
def _negative_alpha(inputs: ReportInputs, claim: Claim) -> Outcome:
    pts = _fig_2_10_points(inputs)
    if pts is None:
        return Outcome(None, no_fig_2_10(inputs))
    neg = {a: g for a, g in pts.items() if a < 0}
    if not neg:
        return Outcome(None, "the Fig. 2.10 sweep has no trimmed α < 0 (config trim.sweep.alpha_deg)")
    osc = sorted(a for a, g in neg.items() if _complex(g, "short_period"))
    real = sorted(a for a, g in neg.items() if g["mode"].isin(["real_fast", "real_slow"]).any())
    evidence = f"complex short-period pair at {len(osc)} of {len(neg)} trimmed α < 0; real roots at {len(real)} of them"
    reason = (
        f"{_oscillatory(pts)}: {_damping_by_sign(inputs)} the reverse of the text's trend, set by the database's "
        "moment curve, which no calibrated parameter reverses (docs/decisions.md, calibration)"
    )
    return Outcome(not osc, evidence, reason)


@evaluator("fig_2_12.both_reduce_speed_thrust")
def _reduce_speed_thrust(inputs: ReportInputs, claim: Claim) -> Outcome:
    both = _both_schedules(inputs)
    if isinstance(both, str):
        return Outcome(None, both)
    parts, holds = [], True
    for name, g in zip(MANEUVERS, both):
        t = trimmed_rows(g)
        v0, v1 = float(t["V_mps"].iloc[0]), float(t["V_mps"].iloc[-1])
        T0, T1 = float(t["thrust_N"].iloc[0]), float(t["thrust_N"].iloc[-1])
        holds &= v1 < v0 and T1 < T0
        parts.append(f"{name}: V {fmt(v0, 3)} → {fmt(v1, 3)} m/s, T {fmt(T0, 3)} → {fmt(T1, 3)} N")
    return Outcome(holds, "; ".join(parts))


@evaluator("fig_2_12.pitch_up_slower")
def _pitch_up_slower(inputs: ReportInputs, claim: Claim) -> Outcome:
    both = _both_schedules(inputs)
    if isinstance(both, str):
        return Outcome(None, both)
    perch, pitch = (float(trimmed_rows(g)["V_mps"].iloc[-1]) for g in both)
    return Outcome(
        pitch < perch, f"trim V at s = 1: perch initiation {fmt(perch, 3)} m/s, pitch-up {fmt(pitch, 3)} m/s"
    )


@evaluator("fig_2_12.pitch_up_more_elevator")
def _pitch_up_more_elevator(inputs: ReportInputs, claim: Claim) -> Outcome:
    both = _both_schedules(inputs)
    if isinstance(both, str):
        return Outcome(None, both)
    perch, pitch = (
        abs(float(trimmed_rows(g)["elevator_deg"].iloc[-1]) - float(trimmed_rows(g)["elevator_deg"].iloc[0]))
        for g in both
    )
    ratio = pitch / perch if perch > 0 else math.inf
    margins = []
    for name in MANEUVERS:
        ends = _plant_ends(inputs, name)
        if ends is not None:
            h0, h1 = (-float(r["Cm_alpha"]) / float(r["CL_alpha"]) for r in ends)
            margins.append(f"{name} {h0:.3f} → {h1:.3f}")
    reason = (
        "the boom's downward swing raises the static margin −C_mα/C_Lα (" + "; ".join(margins) + " of the mac: the "
        "tail leaves the wing's downwash and the c.g. moves forward), so the perch initiation needs more "
        "ruddervator, not less (docs/decisions.md, perch-initiation schedule)"
    )
    return Outcome(
        ratio > (claim.threshold or 0.0),
        f"trim δe change: perch initiation {perch:.2f}°, pitch-up {pitch:.2f}° (ratio {fmt(ratio, 3)})",
        reason,
    )


def _plant_ends(inputs: ReportInputs, maneuver: str) -> tuple[pd.Series, pd.Series] | None:
    """Trimmed plants at the start and end of ``maneuver``'s schedule, or None."""
    pl = inputs.artifact("plants").frame
    g = trimmed_rows(pl[pl["maneuver"] == maneuver]).sort_values("s")
    return (g.iloc[0], g.iloc[-1]) if len(g) >= 2 else None


@evaluator("fig_2_13.sp_frequency_falls")
def _sp_frequency_falls(inputs: ReportInputs, claim: Claim) -> Outcome:
    ends = {m: _plant_ends(inputs, m) for m in MANEUVERS}
    missing = [m for m, e in ends.items() if e is None]
    if missing:
        return Outcome(None, f"config trim.maneuvers has no {', '.join(missing)}")
    parts, holds = [], True
    for m in ends:
        value = metrics.sp_frequency_falls(_frames(inputs), metrics.Target.statement(claim.id, "", f"maneuver={m}"))
        holds &= bool(value.holds)
        parts.append(f"{m}: {value.text} (rad/s)")
    return Outcome(holds, "; ".join(parts))


@evaluator("fig_2_13.perch_sp_damping_falls")
def _perch_damping(inputs: ReportInputs, claim: Claim) -> Outcome:
    ends = _plant_ends(inputs, MANEUVERS[0])
    if ends is None:
        return Outcome(None, f"config trim.maneuvers has no {MANEUVERS[0]}")
    r0, r1 = ends
    z0, z1 = float(r0["sp_zeta"]), float(r1["sp_zeta"])
    l0, l1 = float(r0["tail_arm_m"]), float(r1["tail_arm_m"])
    b0, b1 = float(r0["boom_deg"]), float(r1["boom_deg"])
    reason = (
        f"the configured schedule θ_b = {b0:g}° → {b1:g}° (boom down positive) changes the tail arm "
        f"{l0:.3f} → {l1:.3f} m and the damping does not fall (docs/decisions.md, perch-initiation schedule)"
    )
    return Outcome(z1 < z0, f"short-period ζ {z0:.3f} → {z1:.3f}; tail arm {l0:.3f} → {l1:.3f} m", reason)


def gamma_swing(art: Artifact) -> tuple[float, float]:
    """Peak-to-peak flight-path angle after the command ends, and that time."""
    t_end = float(art.config["simulation"]["t_end_s"])
    after = art.frame[art.frame["t_s"] >= t_end]["gamma_deg"].astype(float)
    return float(after.max() - after.min()) if len(after) else math.nan, t_end


def _simulations(inputs: ReportInputs) -> tuple[Artifact, Artifact] | str:
    """The simulations of both dissertation maneuvers, or the reason one is missing."""
    sims = {m: inputs.simulation(m) for m in MANEUVERS}
    missing = [m for m, a in sims.items() if a is None]
    if missing:
        return f"config trim.maneuvers has no {', '.join(missing)} (not simulated)"
    return sims[MANEUVERS[0]], sims[MANEUVERS[1]]  # type: ignore[return-value]


@evaluator("fig_2_14.stable_responses")
def _stable_responses(inputs: ReportInputs, claim: Claim) -> Outcome:
    sims = _simulations(inputs)
    if isinstance(sims, str):
        return Outcome(None, sims)
    parts, holds = [], True
    for m, art in zip(MANEUVERS, sims):
        e = art.extra
        holds &= bool(e.get("success")) and e.get("status") == "completed"
        parts.append(f"{m}: {e.get('status')} to {fmt(e.get('t_reached_s'), 3)} s")
    return Outcome(holds, "; ".join(parts), "a run did not complete: " + "; ".join(parts))


@evaluator("fig_2_15.pitch_up_slower_sim")
def _pitch_up_slower_sim(inputs: ReportInputs, claim: Claim) -> Outcome:
    sims = _simulations(inputs)
    if isinstance(sims, str):
        return Outcome(None, sims)
    perch, pitch = (float(a.extra["final_V_mps"]) for a in sims)
    return Outcome(pitch < perch, f"final V: perch initiation {fmt(perch, 3)} m/s, pitch-up {fmt(pitch, 3)} m/s")


@evaluator("fig_2_16.pitch_up_more_damped")
def _pitch_up_damped(inputs: ReportInputs, claim: Claim) -> Outcome:
    sims = _simulations(inputs)
    if isinstance(sims, str):
        return Outcome(None, sims)
    (perch, t_end), (pitch, _) = (gamma_swing(a) for a in sims)
    evidence = f"γ peak to peak after t = {t_end:g} s: perch initiation {perch:.2f}°, pitch-up {pitch:.2f}°"
    reason = (
        f"our pitch-up keeps a lightly damped phugoid (γ swings {pitch:.1f}° peak to peak after the command, "
        f"against {perch:.1f}° for the perch initiation; docs/methods/ch2-aircraft.md, maneuver simulation)"
    )
    return Outcome(pitch < perch, evidence, reason)
