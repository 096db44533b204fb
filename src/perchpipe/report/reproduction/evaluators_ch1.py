"""Chapter 1 rows: Table 1.1 and Fig. 1.9's c.p. shift against ours; evaluators of the claims of Figs 1.4-1.9."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from perchpipe.report.reproduction.inputs import ReportInputs
from perchpipe.report.reproduction.references import Claim, Reference
from perchpipe.report.reproduction.verdicts import (
    NOT_REPRODUCIBLE,
    Outcome,
    Row,
    Section,
    evaluate,
    evaluator,
    fmt,
    is_nan,
    missing_row,
    tolerance_text,
    value_row,
    with_unit,
)

__all__ = ["chapter_1"]


def _family(frame: pd.DataFrame, family: str) -> pd.DataFrame:
    """Rows of one wing family, by curvature factor a."""
    return frame[frame["family"] == family].sort_values("a")


def _ends(df: pd.DataFrame) -> tuple[pd.Series, pd.Series] | None:
    """Rows at a = 0 and at the largest a > 0 of a wing-study frame (None if either is missing)."""
    zero = df[np.isclose(df["a"].astype(float), 0.0)]
    positive = df[df["a"].astype(float) > 0]
    if zero.empty or positive.empty:
        return None
    return zero.iloc[0], positive.loc[positive["a"].astype(float).idxmax()]


_NEEDS_SWEEP = "needs a = 0 and some a > 0 in config wing_study.sweep_a"
_NEEDS_DIST = "needs a = 0 and some a > 0 in config wing_study.distribution_a"


def _spanwise(inputs: ReportInputs, family: str = "constant_span") -> dict[float, pd.DataFrame]:
    """Spanwise distributions of one family by curvature factor a, each sorted by y."""
    d = inputs.artifact("distributions").frame
    return {float(a): g.sort_values("y_m") for a, g in _family(d, family).groupby("a")}


def _at_eta(g: pd.DataFrame, eta: float, column: str) -> float:
    """``column`` at the station of the right half-wing nearest η = y/y0."""
    y0 = float(g["y_m"].abs().max())
    right = g[g["y_m"] >= 0]
    i = int(np.argmin(np.abs(right["y_m"].to_numpy() / y0 - eta)))
    return float(right[column].iloc[i])


def _dist_ends(inputs: ReportInputs) -> tuple[float, pd.DataFrame, pd.DataFrame] | None:
    """(largest a, distributions at a = 0, at the largest a), or None without both."""
    by_a = _spanwise(inputs)
    if 0.0 not in by_a or max(by_a) <= 0:
        return None
    amax = max(by_a)
    return amax, by_a[0.0], by_a[amax]


def _root_chord(inputs: ReportInputs) -> float:
    """Root chord c0 of the elliptic wings from the artifact's m.a.c. (c̄ = 8 c0/(3π))."""
    mac = float(inputs.artifact("wing_sweep").frame["mac_m"].iloc[0])
    return 3.0 * math.pi * mac / 8.0


@evaluator("fig_1_4.circulation_centre")
def _circulation_centre(inputs: ReportInputs, claim: Claim) -> Outcome:
    ends = _dist_ends(inputs)
    if ends is None:
        return Outcome(None, _NEEDS_DIST)
    amax, g0, g1 = ends
    c0, c1 = _at_eta(g0, 0.0, "circulation_m2ps"), _at_eta(g1, 0.0, "circulation_m2ps")
    ratio = c1 / c0
    share0 = c0 / float(g0["circulation_m2ps"].mean())
    share1 = c1 / float(g1["circulation_m2ps"].mean())
    evidence = f"Γ(y = 0): a = 0 {fmt(c0)}, a = {amax:g} {fmt(c1)} m²/s (ratio {ratio:.4f})"
    reason = (
        f"the root circulation falls by {1 - ratio:.1%}; relative to the mean circulation it rises by "
        f"{share1 / share0 - 1:+.1%}, so the loading does move inboard, but the validated kernel lowers the "
        "total (docs/methods/ch1-lifting-line.md)"
    )
    return Outcome(ratio > (claim.threshold or 1.0), evidence, reason)


@evaluator("fig_1_4.circulation_tips")
def _circulation_tips(inputs: ReportInputs, claim: Claim) -> Outcome:
    ends = _dist_ends(inputs)
    if ends is None:
        return Outcome(None, _NEEDS_DIST)
    amax, g0, g1 = ends
    c0, c1 = _at_eta(g0, 0.9, "circulation_m2ps"), _at_eta(g1, 0.9, "circulation_m2ps")
    return Outcome(
        c1 / c0 < (claim.threshold or 1.0),
        f"Γ(|y| = 0.9 y0): a = 0 {fmt(c0)}, a = {amax:g} {fmt(c1)} m²/s (ratio {c1 / c0:.4f})",
    )


@evaluator("fig_1_5.downwash_uniform")
def _downwash_uniform(inputs: ReportInputs, claim: Claim) -> Outcome:
    by_a = _spanwise(inputs)
    if 0.0 not in by_a:
        return Outcome(None, "needs a = 0 in config wing_study.distribution_a")
    g = by_a[0.0]
    inner = g[g["y_m"].abs() <= 0.9 * g["y_m"].abs().max()]["downwash_deg"].astype(float)
    cv = float(inner.std() / inner.mean())
    return Outcome(
        cv < (claim.threshold or 0.0),
        f"a = 0: downwash {fmt(inner.min())} … {fmt(inner.max())}° over |y| ≤ 0.9 y0 "
        f"(coefficient of variation {cv:.4f})",
    )


@evaluator("fig_1_5.downwash_shift")
def _downwash_shift(inputs: ReportInputs, claim: Claim) -> Outcome:
    ends = _dist_ends(inputs)
    if ends is None:
        return Outcome(None, _NEEDS_DIST)
    amax, g0, g1 = ends
    r0, r1 = _at_eta(g0, 0.0, "downwash_deg"), _at_eta(g1, 0.0, "downwash_deg")
    t0, t1 = _at_eta(g0, 0.9, "downwash_deg"), _at_eta(g1, 0.9, "downwash_deg")
    return Outcome(
        r1 > r0 and t1 < t0, f"ε(0): {fmt(r0)} → {fmt(r1)}°; ε(0.9 y0): {fmt(t0)} → {fmt(t1)}° (a = 0 → {amax:g})"
    )


@evaluator("fig_1_6.lift_elliptic")
def _lift_elliptic(inputs: ReportInputs, claim: Claim) -> Outcome:
    by_a = _spanwise(inputs)
    if 0.0 not in by_a:
        return Outcome(None, "needs a = 0 in config wing_study.distribution_a")
    g = by_a[0.0]
    y0 = float(g["y_m"].abs().max())
    eta = g["y_m"].to_numpy() / y0
    inner = np.abs(eta) <= 0.9
    lift = g["lift_per_span_Npm"].to_numpy()
    shape = lift / _at_eta(g, 0.0, "lift_per_span_Npm")
    dev = float(np.max(np.abs(shape[inner] - np.sqrt(1 - eta[inner] ** 2))))
    return Outcome(dev < (claim.threshold or 0.0), f"a = 0: largest deviation from the ellipse {dev:.4f} of l(0)")


@evaluator("fig_1_6.lift_centre_forward")
def _lift_centre_forward(inputs: ReportInputs, claim: Claim) -> Outcome:
    ends = _ends(_family(inputs.artifact("wing_sweep").frame, "constant_span"))
    if ends is None:
        return Outcome(None, _NEEDS_SWEEP)
    r0, r1 = ends
    x0, x1 = float(r0["x_cp_m"]), float(r1["x_cp_m"])
    reason = (
        f"with the validated kernel the aft-swept tips carry relatively more load, so the untwisted c.p. moves "
        f"aft by {x1 - x0:.4f} m ({(x1 - x0) / _root_chord(inputs):.1%} of c0); only twist moves it forward "
        "(Fig. 1.9; docs/methods/ch1-lifting-line.md)"
    )
    return Outcome(x1 < x0, f"x_cp: a = 0 {fmt(x0)} m, a = {float(r1['a']):g} {fmt(x1)} m", reason)


def _sweep_change(inputs: ReportInputs, family: str, column: str) -> tuple[float, float, float] | None:
    """(largest a, ``column`` at a = 0, at the largest a) of one family's sweep, or None."""
    ends = _ends(_family(inputs.artifact("wing_sweep").frame, family))
    if ends is None:
        return None
    r0, r1 = ends
    return float(r1["a"]), float(r0[column]), float(r1[column])


def _falls(inputs: ReportInputs, family: str, column: str, label: str, unit: str = "") -> Outcome:
    """Whether ``column`` of ``family``'s sweep is lower at the largest a than at a = 0."""
    ch = _sweep_change(inputs, family, column)
    if ch is None:
        return Outcome(None, _NEEDS_SWEEP)
    a, v0, v1 = ch
    return Outcome(v1 < v0, f"{label}: a = 0 {fmt(v0)}{unit}, a = {a:g} {fmt(v1)}{unit}")


@evaluator("table_1_1.ld_falls_arc")
def _ld_falls_arc(inputs: ReportInputs, claim: Claim) -> Outcome:
    return _falls(inputs, "constant_arc_length", "lift_to_drag", "L/D at constant arc length")


@evaluator("table_1_1.arc_costs_more")
def _arc_costs_more(inputs: ReportInputs, claim: Claim) -> Outcome:
    arc = _sweep_change(inputs, "constant_arc_length", "lift_to_drag")
    span = _sweep_change(inputs, "constant_span", "lift_to_drag")
    if arc is None or span is None:
        return Outcome(None, _NEEDS_SWEEP)
    d_arc, d_span = arc[2] - arc[1], span[2] - span[1]
    return Outcome(
        d_arc < d_span,
        f"L/D change from a = 0 to a = {arc[0]:g}: constant arc length {d_arc:+.4g}, constant span {d_span:+.4g}",
    )


@evaluator("table_1_1.drag_peak_constant_span")
def _drag_peak(inputs: ReportInputs, claim: Claim) -> Outcome:
    df = _family(inputs.artifact("wing_sweep").frame, "constant_span")
    if len(df) < 3:
        return Outcome(None, "needs at least three values in config wing_study.sweep_a")
    drag = df["drag_N"].astype(float).to_numpy()
    a = df["a"].astype(float).to_numpy()
    k = int(np.argmax(drag))
    rise0, rise1 = drag[k] / drag[0] - 1, drag[k] / drag[-1] - 1
    thr = claim.threshold or 0.0
    holds = 0 < k < len(drag) - 1 and rise0 > thr and rise1 > thr
    evidence = (
        f"largest drag {fmt(drag[k])} N at a = {a[k]:g}; D(a = {a[0]:g}) = {fmt(drag[0])} N, "
        f"D(a = {a[-1]:g}) = {fmt(drag[-1])} N"
    )
    if 0 < k < len(drag) - 1:
        reason = (
            f"our drag peaks at a = {a[k]:g}, only {rise0:.2%} above a = {a[0]:g}, and falls "
            f"{1 - drag[-1] / drag[k]:.1%} by a = {a[-1]:g}"
        )
    else:
        reason = f"our drag is largest at the end a = {a[k]:g} of the range"
    pub = _family(inputs.artifact("table_1_1").frame, "constant_span")
    if "published_drag_N" in pub and pub["published_drag_N"].notna().sum() >= 2:
        pub = pub[pub["published_drag_N"].notna()]
        j = int(np.argmax(pub["published_drag_N"].to_numpy()))
        p0 = float(pub["published_drag_N"].iloc[0])
        reason += (
            f"; the published table peaks at a = {float(pub['a'].iloc[j]):g}, "
            f"{float(pub['published_drag_N'].iloc[j]) / p0 - 1:.1%} above a = {float(pub['a'].iloc[0]):g}"
        )
    return Outcome(holds, evidence, reason + " (docs/methods/ch1-lifting-line.md)")


@evaluator("conclusion.lift_falls")
def _lift_falls(inputs: ReportInputs, claim: Claim) -> Outcome:
    return _falls(inputs, "constant_span", "lift_N", "lift at constant span", " N")


@evaluator("conclusion.ld_falls_span")
def _ld_falls_span(inputs: ReportInputs, claim: Claim) -> Outcome:
    ld = _sweep_change(inputs, "constant_span", "lift_to_drag")
    lift = _sweep_change(inputs, "constant_span", "lift_N")
    drag = _sweep_change(inputs, "constant_span", "drag_N")
    if ld is None or lift is None or drag is None:
        return Outcome(None, _NEEDS_SWEEP)
    a, v0, v1 = ld
    reason = (
        f"at constant span our drag falls faster than the lift ({drag[2] / drag[1] - 1:+.1%} against "
        f"{lift[2] / lift[1] - 1:+.1%} from a = 0 to {a:g}), so L/D rises; the published a > 0 rows have both "
        "rising (docs/methods/ch1-lifting-line.md)"
    )
    return Outcome(v1 < v0, f"L/D at constant span: a = 0 {fmt(v0)}, a = {a:g} {fmt(v1)}", reason)


@evaluator("fig_1_9.cg_fixed")
def _cg_fixed(inputs: ReportInputs, claim: Claim) -> Outcome:
    cp = inputs.artifact("cp_shift").frame
    x = np.concatenate([cp["x_cg_m"].to_numpy(float), cp["x_cg_twisted_m"].to_numpy(float)])
    spread = float(x.max() - x.min())
    return Outcome(
        spread < (claim.threshold or 0.0),
        f"x_cg = {fmt(float(np.mean(x)), 6)} m, spread {spread:.2e} m over a = {cp['a'].min():g} … {cp['a'].max():g}",
    )


@evaluator("fig_1_9.twist_moves_cp_forward")
def _twist_cp_forward(inputs: ReportInputs, claim: Claim) -> Outcome:
    cp = inputs.artifact("cp_shift").frame
    pos = cp[cp["a"].astype(float) > 0]
    if pos.empty:
        return Outcome(None, "needs some a > 0 in config wing_study.sweep_a")
    forward = bool((pos["x_cp_twisted_m"] < pos["x_cp_untwisted_m"]).all())
    dcg = float((cp["x_cg_twisted_m"] - cp["x_cg_m"]).abs().max())
    last = pos.loc[pos["a"].astype(float).idxmax()]
    return Outcome(
        forward and dcg < (claim.threshold or 0.0),
        f"a = {float(last['a']):g}: x_cp {fmt(float(last['x_cp_untwisted_m']))} → "
        f"{fmt(float(last['x_cp_twisted_m']))} m with twist; largest c.g. change {dcg:.2e} m",
    )


def chapter_1(inputs: ReportInputs, ref: Reference) -> Section:
    """Chapter 1 of the report: Table 1.1 row by row, Fig. 1.9's c.p. shift and the claims of Figs 1.4-1.9."""
    sec = Section(1, ["table_1_1", "wing_sweep", "distributions", "cp_shift", "published", "claims"])
    table = inputs.artifact("table_1_1").frame
    rows: list[Row] = []
    families = sorted(table["family"].unique(), key=lambda f: (f != "constant_span", f))  # the published order
    for family in families:
        fam = table[table["family"] == family].sort_values("a")
        zero = fam[np.isclose(fam["a"].astype(float), 0.0)]
        for _, r in fam.iterrows():
            a = float(r["a"])
            for q, label in (("lift_N", "lift"), ("drag_N", "drag"), ("lift_to_drag", "L/D")):
                p = ref.value(f"table_1_1.{q}")
                rid, item = f"table_1_1.{family}.a{a:g}.{q}", f"{family.replace('_', ' ')}, a = {a:g}: {label}"
                pub = r.get(f"published_{q}")
                ours = float(r[q])
                if is_nan(pub):
                    rows.append(
                        Row(
                            rid,
                            item,
                            p.source,
                            "not given",
                            with_unit(fmt(ours), p.unit),
                            None,
                            tolerance_text(p),
                            NOT_REPRODUCIBLE,
                            f"the dissertation's Table 1.1 has no row a = {a:g}",
                        )
                    )
                    continue

                def reason(r: pd.Series = r, zero: pd.DataFrame = zero, a: float = a) -> str:
                    text = (
                        "not reproducible with the validated kernel: the published a > 0 rows have the drag rising "
                        "with curvature"
                    )
                    if len(zero) and not is_nan(zero["published_drag_N"].iloc[0]) and a > 0:
                        z = zero.iloc[0]
                        published_ratio = float(r["published_drag_N"]) / float(z["published_drag_N"])
                        text += (
                            f" (D(a = {a:g})/D(0): published {published_ratio:.3f}, "
                            f"ours {float(r['drag_N']) / float(z['drag_N']):.3f})"
                        )
                    return text + (
                        "; the vortex-lattice check on the same curved wing agrees with our solver "
                        "(docs/methods/ch1-lifting-line.md)"
                    )

                rows.append(
                    value_row(
                        p, ours, with_unit(fmt(ours), p.unit), published=float(pub), reason=reason, rid=rid, item=item
                    )
                )
    sec.blocks.append(("Table 1.1: gull wings (AR 10, α = 3°)", rows))

    cp = inputs.artifact("cp_shift")
    p = ref.value("fig_1_9.cp_shift")
    pub = cp.extra.get("published_cp_shift_root_chords")
    shift = cp.frame[cp.frame["a"].astype(float) > 0]
    cp_rows: list[Row] = []
    if is_nan(pub):
        cp_rows.append(
            Row(
                p.id,
                p.item,
                p.source,
                "not given",
                "—",
                None,
                tolerance_text(p),
                NOT_REPRODUCIBLE,
                "the artifact carries no published value",
            )
        )
    elif shift.empty:
        cp_rows.append(missing_row(p, _NEEDS_SWEEP))
    else:
        best = shift.loc[shift["cp_shift_by_twist_root_chords"].astype(float).idxmax()]
        ours = float(best["cp_shift_by_twist_root_chords"])
        twist = cp.config.get("twist_max_deg")

        def cp_reason() -> str:
            return (
                f"not reproduced (docs/methods/ch1-lifting-line.md): with θ_max = {fmt(twist)}° the twisted c.p. "
                f"at a = {float(best['a']):g} lies {ours:.1%} of c0 ahead of the untwisted one and "
                f"{float(best['cp_shift_twisted_root_chords']):.1%} ahead of the straight wing's"
            )

        cp_rows.append(
            value_row(
                p,
                ours,
                f"{fmt(ours, 3)} root chords (a = {float(best['a']):g})",
                published=float(pub),
                reason=cp_reason,
            )
        )
    claims = [evaluate(inputs, c) for c in ref.claims_of(1)]
    sec.blocks.append(("Figs 1.3–1.9 and the text: trends", cp_rows + claims))
    return sec
