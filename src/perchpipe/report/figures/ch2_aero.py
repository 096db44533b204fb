"""Chapter 2 figures of the aircraft and its aerodynamics: Figs 2.2, 2.3, 2.7 and 2.8.

Each function takes frames (section polars, the tail and wing-body tables) or the aircraft
definition and returns a figure; :data:`AERO_FIGURES` maps a figure name to its renderer.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.report.figures.style import plt

#: Reynolds number of the section curves of Fig. 2.3 (the table's nearest Re is drawn).
SECTION_FIGURE_RE = 2.0e5


def _section_slice(df: pd.DataFrame, reynolds: float = SECTION_FIGURE_RE) -> tuple[pd.DataFrame, float, float]:
    """Rows of a long-form polar at the flap nearest 0° and the Re nearest ``reynolds`` (in log Re)."""
    flaps = np.unique(df["flap_deg"].to_numpy(dtype=float))
    flap = float(flaps[np.argmin(np.abs(flaps))])
    res = np.unique(df["Re"].to_numpy(dtype=float))
    finite = res[np.isfinite(res)]
    re_pick = float(finite[np.argmin(np.abs(np.log(finite / reynolds)))]) if finite.size else float(res[0])
    same_re = df["Re"].isna() if not finite.size else np.isclose(df["Re"], re_pick)
    sub = df[np.isclose(df["flap_deg"], flap) & same_re].sort_values("alpha_deg")
    return sub, flap, re_pick


def section_lift_figure(polars: Mapping[str, pd.DataFrame]) -> plt.Figure:
    """Fig. 2.3: section lift curves cl(α) and drag polars cd(cl) of the aircraft's airfoils.

    ``polars`` maps a legend label (airfoil key) to its long-form polar
    (``alpha_deg, flap_deg, Re, cl, cd, cm``); each is drawn at flap 0° (the nearest) and the
    Re nearest 2e5. Points where NeuralFoil's confidence is below 0.5 are marked.
    """
    if not polars:
        raise ValueError("section_lift_figure: no polars given")
    fig, (ax_l, ax_d) = plt.subplots(1, 2, figsize=(11, 4.4))
    res_used = []
    for i, (label, df) in enumerate(polars.items()):
        sub, flap, re_pick = _section_slice(df)
        res_used.append(re_pick)
        color = f"C{i}"
        style = "--" if "tail" in label.lower() else "-"
        text = f"{label} (Re {re_pick:.3g})" if np.isfinite(re_pick) else label
        if flap != 0.0:
            text += f", flap {flap:g}°"
        ax_l.plot(sub["alpha_deg"], sub["cl"], style, color=color, label=text)
        ax_d.plot(sub["cd"], sub["cl"], style, color=color, label=label)
        if "confidence" in sub and sub["confidence"].notna().any():
            low = sub[sub["confidence"] < 0.5]
            ax_l.plot(low["alpha_deg"], low["cl"], "x", color=color, ms=4)
            ax_d.plot(low["cd"], low["cl"], "x", color=color, ms=4)
    ax_l.axhline(0.0, color="k", lw=0.5)
    ax_l.axvline(0.0, color="k", lw=0.5)
    ax_l.set_xlabel("Angle of attack α, deg")
    ax_l.set_ylabel("Section lift coefficient $c_l$")
    ax_l.set_title("Section lift curves, flap 0°")
    ax_l.legend(fontsize=8)
    ax_d.set_xlabel("Section drag coefficient $c_d$")
    ax_d.set_ylabel("Section lift coefficient $c_l$")
    ax_d.set_title("Drag polars (x: NeuralFoil confidence < 0.5)")
    ax_d.set_xlim(0.0, min(0.1, float(np.nanmax([_section_slice(df)[0]["cd"].max() for df in polars.values()])) * 1.05))
    ax_d.legend(fontsize=8)
    fig.tight_layout()
    return fig


def aircraft_figure(aircraft_def: Mapping[str, Any], states: Mapping[str, Mapping[str, float]]) -> plt.Figure:
    """Top and side views of the ARES-C in each morph state (boom, tail incidence, wing incidence)."""
    from perchpipe.aircraft import airframe as ac_mod

    ac = ac_mod.aircraft_from_mapping(aircraft_def)
    wing, tail = ac.wing, ac.tail
    fig, (top, side) = plt.subplots(2, 1, figsize=(8, 8), gridspec_kw={"height_ratios": [1.6, 1]})
    y = np.linspace(-0.5 * wing.span_m, 0.5 * wing.span_m, 401)
    c = ac_mod.wing_chord(wing, y)
    x_le, x_te = wing.quarter_chord_x_m - 0.25 * c, wing.quarter_chord_x_m + 0.75 * c
    top.plot(y, x_le, "k", y, x_te, "k")
    top.plot([y[0], y[0]], [x_le[0], x_te[0]], "k", [y[-1], y[-1]], [x_le[-1], x_te[-1]], "k")
    for sign in (-1, 1):
        flap_y = sign * np.linspace(wing.flaperon_inner_y_m, wing.flaperon_outer_y_m, 50)
        fc = ac_mod.wing_chord(wing, flap_y)
        top.fill_between(flap_y, wing.quarter_chord_x_m + 0.5 * fc, wing.quarter_chord_x_m + 0.75 * fc, color="0.8")
    tail_chord = tail.area_m2 / tail.panel_span_m
    half = 0.5 * tail.panel_span_m * np.cos(np.radians(tail.dihedral_deg))
    for i, (label, st) in enumerate(states.items()):
        color = f"C{i}"
        boom = np.radians(st["boom_deg"])
        xt, zt = ac_mod.tail_position(tail, boom)
        top.plot([0, 0], [tail.hinge_x_m, float(xt)], color=color, lw=2)
        top.add_patch(
            plt.Rectangle(
                (-half, float(xt) - 0.25 * tail_chord), 2 * half, tail_chord, fill=False, ec=color, label=label
            )
        )
        # Side view: body as a thick chord line, outboard wing chord rotated by i_w, boom, tail.
        side.plot([0, wing.center_body_chord_m], [0, 0], color="k", lw=6, solid_capstyle="round", alpha=0.3)
        inc = np.radians(st.get("incidence_deg", 0.0))
        xc = wing.quarter_chord_x_m
        side.plot(
            [xc - 0.25 * wing.root_chord_m * np.cos(inc), xc + 0.75 * wing.root_chord_m * np.cos(inc)],
            [0.25 * wing.root_chord_m * np.sin(inc), -0.75 * wing.root_chord_m * np.sin(inc)],
            color=color,
            lw=1.5,
        )
        side.plot([tail.hinge_x_m, float(xt)], [tail.hinge_z_m, float(zt)], color=color, lw=2, label=label)
        # the tail chord's incidence to the fuselage, nose-up: θ_b − θ_t (θ_t from the boom, leading edge down)
        ti = np.radians(st.get("boom_deg", 0.0) - st.get("tail_incidence_deg", st.get("boom_deg", 0.0)))
        side.plot(
            [float(xt) - 0.25 * tail_chord * np.cos(ti), float(xt) + 0.75 * tail_chord * np.cos(ti)],
            [float(zt) + 0.25 * tail_chord * np.sin(ti), float(zt) - 0.75 * tail_chord * np.sin(ti)],
            color=color,
            lw=3,
        )
    top.invert_yaxis()
    top.set_aspect("equal")
    top.set_xlabel("y, m")
    top.set_ylabel("x (aft), m")
    top.set_title(f"{ac.name}: top view (shaded: flaperons); tail drawn as its horizontal projection")
    top.legend(fontsize=8)
    side.set_aspect("equal")
    side.set_xlabel("x (aft), m")
    side.set_ylabel("z (up), m")
    side.set_title("Side view: outboard wing chord, boom and tail in each morph state")
    side.legend(fontsize=8)
    return fig


def tail_loads_figure(tail: pd.DataFrame) -> plt.Figure:
    """Fig 2.7: tail C_L, C_D and C_M (about its quarter chord) against α_tail for several δe."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    elevators = np.unique(tail["elevator_deg"])
    for d in elevators[:: max(1, len(elevators) // 5)]:
        g = tail[tail["elevator_deg"] == d].sort_values("alpha_tail_deg")
        for ax, col in zip(axes, ("CL", "CD", "CM_c4")):
            ax.plot(g["alpha_tail_deg"], g[col], label=f"δe = {d:g}°")
    for ax, lab in zip(axes, ("$C_L$ (pitch plane, × cos²Γ)", "$C_D$", "$C_{M,c/4}$")):
        ax.set_xlabel("Tail angle of attack, deg")
        ax.set_ylabel(lab)
    axes[0].legend(fontsize=8)
    fig.suptitle("Tail loads (on the tail's area) against angle of attack and ruddervator")
    fig.tight_layout()
    return fig


def wingbody_loads_figure(wb: pd.DataFrame) -> plt.Figure:
    """Fig 2.8: wing-body C_L, C_D, C_M (about the nose) against α for several i_w; downwash at the tail."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    boom0 = float(np.unique(wb["boom_deg"])[0])
    base = (
        wb[(wb["flaperon_deg"] == 0.0) & (wb["boom_deg"] == boom0)]
        if (wb["flaperon_deg"] == 0.0).any()
        else wb[wb["boom_deg"] == boom0]
    )
    for inc in np.unique(base["incidence_deg"]):
        g = base[base["incidence_deg"] == inc].sort_values("alpha_deg")
        for ax, col in zip(axes.flat[:3], ("CL", "CD", "CM_nose")):
            ax.plot(g["alpha_deg"], g[col], label=f"$i_w$ = {inc:g}°")
    sub = (
        wb[(wb["incidence_deg"] == 0.0) & (wb["flaperon_deg"] == 0.0)]
        if ((wb["incidence_deg"] == 0.0) & (wb["flaperon_deg"] == 0.0)).any()
        else wb
    )
    for boom in np.unique(sub["boom_deg"]):
        g = sub[sub["boom_deg"] == boom].sort_values("alpha_deg")
        axes[1, 1].plot(g["alpha_deg"], g["downwash_tail_deg"], label=f"θ_b = {boom:g}°")
    for ax, lab in zip(axes.flat, ("$C_L$", "$C_D$", "$C_M$ about the nose", "Downwash at the tail, deg")):
        ax.set_xlabel("Angle of attack α, deg")
        ax.set_ylabel(lab)
        ax.legend(fontsize=7)
    fig.suptitle("Wing-body loads against α and wing incidence (δa = 0); downwash at the tail against boom angle")
    fig.tight_layout()
    return fig


AERO_FIGURES: dict[str, Callable[..., plt.Figure]] = {
    "fig_2_7_tail_loads": lambda d, ac: tail_loads_figure(d["tail"]),
    "fig_2_8_wingbody_loads": lambda d, ac: wingbody_loads_figure(d["wingbody"]),
    "fig_2_2_aircraft": lambda d, ac: aircraft_figure(
        ac,
        {
            "cruise (θ_b −15°, θ_t −15°: level tail)": {
                "boom_deg": ac["nominal"]["boom_deg"],
                "tail_incidence_deg": ac["nominal"]["tail_incidence_deg"],
                "incidence_deg": 0.0,
            },
            "perch initiation (θ_b +45°, θ_t +45°, i_w −5°)": {
                "boom_deg": 45.0,
                "tail_incidence_deg": 45.0,
                "incidence_deg": -5.0,
            },
        },
    ),
}
