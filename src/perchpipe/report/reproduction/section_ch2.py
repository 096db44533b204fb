"""Chapter 2 rows: Table 2.1 (aero database), trim (Fig. 2.9), stability (Figs 2.10, 2.13), maneuvers (Fig. 2.16)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.report.reproduction.evaluators_ch2 import fig_2_10_flaperon, gamma_swing, no_fig_2_10, trimmed_rows
from perchpipe.report.reproduction.inputs import ReportInputs
from perchpipe.report.reproduction.names import MANEUVERS, SIMULATION_PREFIX
from perchpipe.report.reproduction.references import Reference
from perchpipe.report.reproduction.render import markdown_table
from perchpipe.report.reproduction.section_calibration import SOURCES as CALIBRATION_SOURCES
from perchpipe.report.reproduction.section_calibration import calibration_block
from perchpipe.report.reproduction.verdicts import (
    DIFFERS,
    NOT_REPRODUCIBLE,
    REPRODUCED,
    Row,
    Section,
    compare,
    evaluate,
    fmt,
    is_nan,
    missing_row,
    published_text,
    tolerance_text,
    value_row,
)

__all__ = ["chapter_2"]


def _axis_range(frame: pd.DataFrame, column: str) -> tuple[float, float, int]:
    """(least, largest, count) of the distinct values of a table axis."""
    values = np.unique(frame[column].astype(float))
    return float(values.min()), float(values.max()), len(values)


def chapter_2(inputs: ReportInputs, ref: Reference) -> Section:
    """Chapter 2 of the report: Table 2.1, trim, stability (with our eigenvalue table) and the maneuvers."""
    sims = [f"{SIMULATION_PREFIX}{m}" for m in MANEUVERS if f"{SIMULATION_PREFIX}{m}" in inputs.paths]
    sec = Section(
        2,
        ["wingbody", "tail", *CALIBRATION_SOURCES, "trim_sweep", "trim_maneuvers", "eigenvalues", "plants", *sims]
        + ["published", "claims"],
    )
    wb, tail = inputs.artifact("wingbody").frame, inputs.artifact("tail").frame
    rows: list[Row] = []
    axes = {
        "alpha_deg": ("wingbody", wb, "alpha_deg"),
        "incidence_deg": ("wingbody", wb, "incidence_deg"),
        "boom_deg": ("wingbody", wb, "boom_deg"),
        "flaperon_deg": ("wingbody", wb, "flaperon_deg"),
        "elevator_deg": ("tail", tail, "elevator_deg"),
    }
    for axis in ("alpha_deg", "incidence_deg", "boom_deg", "tail_incidence_deg", "flaperon_deg", "elevator_deg"):
        p = ref.value(f"table_2_1.{axis}")
        if axis == "tail_incidence_deg":
            lo, hi, n = _axis_range(tail, "alpha_tail_deg")
            rows.append(
                Row(
                    p.id,
                    p.item,
                    p.source,
                    published_text(p),
                    f"not a table axis (tail α_t {lo:g} … {hi:g}°)",
                    None,
                    tolerance_text(p),
                    DIFFERS,
                    f"θ_t is not a table axis: the tail table runs over the tail's own angle of attack "
                    f"α + θ_b − θ_t − ε ({lo:g} … {hi:g}°, {n} values), and the lookup continues it linearly beyond "
                    "(docs/methods/ch2-aircraft.md, aero database)",
                )
            )
            continue
        component, frame, column = axes[axis]
        lo, hi, n = _axis_range(frame, column)
        rows.append(
            value_row(
                p,
                (lo, hi),
                f"{lo:g} … {hi:g} deg ({n} values)",
                reason=lambda c=component, a=axis, lo=lo, hi=hi: (
                    f"the configured grid ({lo:g} … {hi:g}°) does not span the published range (config aero.{c}.{a})"
                ),
            )
        )
    p = ref.value("aero.combinations")
    n_wb, n_tail = len(wb), len(tail)
    rows.append(
        value_row(
            p,
            float(n_wb + n_tail),
            f"{n_wb + n_tail:,} rows (wing-body {n_wb:,} + tail {n_tail:,})",
            reason=lambda: "the configured grids (config aero) are coarser than the dissertation's",
        )
    )
    sec.blocks.append(("Table 2.1: the aerodynamic database", rows))

    # trim
    sweep = inputs.artifact("trim_sweep")
    trimmed = trimmed_rows(sweep.frame)
    optimum = {float(k): v for k, v in sweep.extra.get("optimum", {}).items()}
    rows = []
    p = ref.value("fig_2_9.thrust_to_weight")
    if trimmed.empty:
        rows.append(missing_row(p, "no trimmed point in the sweep"))
    else:
        tw = trimmed["thrust_to_weight"].astype(float)
        best = trimmed.loc[tw.idxmin()]
        positive = trimmed[trimmed["alpha_deg"].astype(float) >= 0]["thrust_to_weight"].astype(float)
        rows.append(
            value_row(
                p,
                float(tw.median()),
                f"{fmt(tw.median(), 3)} (median of {len(tw)} points; {fmt(tw.min(), 3)} … {fmt(tw.max(), 3)})",
                reason=lambda: (
                    f"the stand-in aircraft (config/aircraft/ares_c.yaml; docs/methods/ch2-aircraft.md [A]) is cleaner "
                    f"than ARES: its trim T/W is {fmt(positive.min(), 3)} … {fmt(positive.max(), 3)} for α ≥ 0 and "
                    f"at least {fmt(tw.min(), 3)} (α = {float(best['alpha_deg']):g}°, δa = "
                    f"{float(best['flaperon_deg']):g}°), the same order as the published {fmt(p.value)}"
                ),
            )
        )
    p = ref.value("fig_2_9.alpha_min_thrust_deg")
    pos = {f: v for f, v in optimum.items() if f > 0 and not is_nan(v.get("alpha_min_thrust_deg"))}
    if not pos:
        rows.append(missing_row(p, "config trim.sweep.flaperon_deg has no positive setting with a trimmed optimum"))
    else:
        results = [(f, float(v["alpha_min_thrust_deg"])) for f, v in sorted(pos.items())]
        compared = [(compare(p, a), f, a) for f, a in results]
        worst = max(compared, key=lambda c: (not c[0][1], abs(c[0][0] or 0.0)))
        text = ", ".join(f"{a:g}° (δa = {f:g}°)" for f, a in results)
        ok = all(c[0][1] for c in compared)
        rows.append(
            Row(
                p.id,
                p.item,
                p.source,
                published_text(p),
                text,
                worst[0][0],
                tolerance_text(p),
                REPRODUCED if ok else DIFFERS,
                "" if ok else f"the sweep's minimum-thrust α is {worst[2]:g}° at δa = {worst[1]:g}°",
            )
        )
    p = ref.value("fig_2_9.alpha_min_power_deg")
    power = ", ".join(
        f"{float(v['alpha_min_power_deg']):g}° (δa = {f:g}°)"
        for f, v in sorted(optimum.items())
        if not is_nan(v.get("alpha_min_power_deg"))
    )
    rows.append(
        Row(
            p.id,
            p.item,
            p.source,
            "not given",
            power or "—",
            None,
            "—",
            NOT_REPRODUCIBLE,
            "the dissertation's range is lost in the OCR text",
        )
    )
    rows += [evaluate(inputs, c) for c in ref.claims_of(2, "fig_2_9.") + ref.claims_of(2, "fig_2_12.")]
    sec.blocks.append(("Trim (Figs 2.9, 2.11, 2.12)", rows))

    # stability
    rows = [evaluate(inputs, c) for c in ref.claims_of(2, "fig_2_10.") + ref.claims_of(2, "fig_2_13.")]
    p = ref.value("fig_2_10.eigenvalues")
    rows.append(
        Row(
            p.id,
            p.item,
            p.source,
            "not given",
            "see the table below",
            None,
            "—",
            NOT_REPRODUCIBLE,
            "Fig. 2.10 plots the eigenvalues; the text gives no numbers",
        )
    )
    sec.blocks.append(("Stability (Figs 2.10, 2.13)", rows))
    sec.blocks.append(
        ("Our eigenvalues at the trim optimum points (no published numbers)", _eigen_table(inputs, ref, optimum))
    )

    # simulation
    rows = []
    for m in MANEUVERS:
        art = inputs.simulation(m)
        for what in ("peak_alpha_deg", "final_alpha_deg"):
            p = ref.value(f"fig_2_16.{m}.{what}")
            if art is None:
                rows.append(missing_row(p, f"config trim.maneuvers has no {m} (not simulated)"))
                continue
            e = art.extra
            if not e.get("success"):
                rows.append(
                    Row(
                        p.id,
                        p.item,
                        p.source,
                        published_text(p),
                        "—",
                        None,
                        tolerance_text(p),
                        DIFFERS,
                        f"the simulation ended {e.get('status')}: {e.get('message')}",
                    )
                )
                continue
            ours = float(e[what])
            text = (
                f"{ours:.2f}° at t = {fmt(e.get('t_peak_alpha_s'), 3)} s"
                if what == "peak_alpha_deg"
                else f"{ours:.2f}° at t = {fmt(e.get('t_reached_s'), 3)} s"
            )
            swing, t_end = gamma_swing(art)

            def sim_reason(
                what: str = what, e: Mapping[str, Any] = e, swing: float = swing, t_end: float = t_end, m: str = m
            ) -> str:
                if what == "peak_alpha_deg":
                    steady = ref.value(f"fig_2_16.{m}.final_alpha_deg").value
                    pub = ref.value(f"fig_2_16.{m}.peak_alpha_deg").value
                    overshoot = float(e["peak_alpha_deg"]) - float(e["final_alpha_deg"])
                    return (
                        f"our α overshoots its final value by {overshoot:.2f}° "
                        f"(published: {fmt((pub or 0.0) - (steady or 0.0), 3)}° over {fmt(steady)}°); "
                        f"after the command ends at t = {t_end:g} s the phugoid swings γ by {swing:.1f}° peak to peak "
                        "(docs/methods/ch2-aircraft.md, maneuver simulation)"
                    )
                return (
                    f"at t = {fmt(e.get('t_reached_s'), 3)} s the lightly damped phugoid is still swinging (γ "
                    f"{swing:.1f}° peak to peak after the command ends)"
                )

            rows.append(value_row(p, ours, text, reason=sim_reason))
    rows += [
        evaluate(inputs, c)
        for c in ref.claims_of(2, "fig_2_14.") + ref.claims_of(2, "fig_2_15.") + ref.claims_of(2, "fig_2_16.")
    ]
    sec.blocks.append(("Maneuver simulation (Figs 2.14–2.16)", rows))
    sec.blocks.append(calibration_block(inputs))
    return sec


def _eigen_table(inputs: ReportInputs, ref: Reference, optimum: Mapping[float, Mapping[str, Any]]) -> str:
    """Markdown table of our eigenvalues at the trim optimum points of Fig. 2.10's flaperon setting."""
    flap = fig_2_10_flaperon(inputs)
    opt = next((v for f, v in optimum.items() if math.isclose(f, flap)), None)
    if opt is None:
        return f"Not computed: {no_fig_2_10(inputs)}."
    ev = inputs.artifact("eigenvalues").frame
    sweep = ev[(ev["source"] == "sweep") & np.isclose(ev["flaperon_deg"].astype(float), flap)]
    lines = [
        [
            "trim point",
            "α (deg)",
            "V (m/s)",
            "mode",
            "eigenvalue (1/s)",
            "ω_n (rad/s)",
            "ζ",
            "period (s)",
            "t½ / t×2 (s)",
        ]
    ]
    for label, key in (("minimum thrust", "alpha_min_thrust_deg"), ("minimum power", "alpha_min_power_deg")):
        alpha = opt.get(key)
        if is_nan(alpha):
            continue
        pts = sweep[np.isclose(sweep["alpha_deg"].astype(float), float(alpha))]
        pts = pts[pts["mode"].notna()]
        seen: set[tuple[str, float]] = set()
        for r in pts.itertuples():
            im = abs(float(r.imag_radps))
            if (str(r.mode), round(float(r.real_per_s), 9)) in seen:
                continue
            seen.add((str(r.mode), round(float(r.real_per_s), 9)))
            eig = f"{float(r.real_per_s):.4g} ± {im:.4g}i" if im > 0 else f"{float(r.real_per_s):.4g}"
            half = r.t_half_s if not is_nan(r.t_half_s) else r.t_double_s
            tag = "" if is_nan(half) else (" (×2)" if is_nan(r.t_half_s) else "")
            lines.append(
                [
                    f"{label}, δa = {flap:g}°",
                    f"{float(alpha):g}",
                    fmt(r.V_mps, 4),
                    str(r.mode),
                    eig,
                    fmt(r.wn_radps, 4),
                    fmt(r.zeta, 3),
                    fmt(r.period_s, 4),
                    fmt(half, 3) + tag,
                ]
            )
    if len(lines) == 1:
        return "Not computed: the trim optimum points have no eigenvalues (untrimmed)."
    return markdown_table(lines)
