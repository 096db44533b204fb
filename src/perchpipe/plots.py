"""Figures regenerated from the Parquet artifacts (one function per dissertation figure).

Every renderer reads only artifacts, never recomputes physics, and writes its
PNG atomically. Entry point for the ``figures_*`` rules:
:func:`render_wing_figure`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from perchpipe.io import atomic_path, read_parquet  # noqa: E402

plt.rcParams.update({"figure.dpi": 120, "savefig.dpi": 150, "axes.grid": True, "grid.alpha": 0.3})


def _save(fig: plt.Figure, output: str | Path) -> None:
    with atomic_path(output) as tmp:
        fig.savefig(tmp, format="png", bbox_inches="tight")
    plt.close(fig)


def _curves(df: pd.DataFrame, family: str) -> list[tuple[float, pd.DataFrame]]:
    sub = df[df["family"] == family]
    return [(a, g.sort_values("y_m")) for a, g in sub.groupby("a", sort=True)]


def planform_figure(planforms: pd.DataFrame, family: str, title: str) -> plt.Figure:
    """Top view of the gull wings of one family (Figs 1.3, 1.8): x downstream drawn downwards."""
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for i, (a, g) in enumerate(_curves(planforms, family)):
        color = f"C{i}"
        outline_y = np.concatenate([g["y_m"], g["y_m"][::-1]])
        outline_x = np.concatenate([g["x_le_m"], g["x_te_m"][::-1]])
        ax.plot(outline_y, outline_x, color=color, label=f"a = {a:g}")
        ax.plot(g["y_m"], g["x_qc_m"], color=color, ls="--", lw=0.8)
        ax.plot([0.0], [g["x_cg_m"].iloc[0]], marker="+", color=color, ms=10)
    ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_xlabel("Spanwise coordinate y, m")
    ax.set_ylabel("Streamwise x, m")
    ax.set_title(title + " (dashed: quarter-chord line, +: c.g.)")
    ax.legend(loc="lower center", ncols=4, fontsize=8)
    return fig


def distribution_figure(distributions: pd.DataFrame, column: str, ylabel: str, title: str) -> plt.Figure:
    """One spanwise distribution for each curvature of the constant-span family (Figs 1.4–1.7)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for a, g in _curves(distributions, "constant_span"):
        ax.plot(g["y_m"], g[column], label=f"a = {a:g}")
    ax.set_xlabel("Spanwise coordinate y, m")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return fig


def cp_cg_figure(cp: pd.DataFrame) -> plt.Figure:
    """Fig 1.9: c.p. of untwisted and twisted constant-span gull wings, and the c.g., against a."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(cp["a"], cp["x_cp_untwisted_m"], label="$x_{cp}$, untwisted wing")
    ax.plot(cp["a"], cp["x_cp_twisted_m"], ls=":", label="$x_{cp}$, twisted wing")
    ax.plot(cp["a"], cp["x_cg_m"], ls="--", color="k", label="$x_{cg}$, both wings")
    ax.set_xlabel("Curvature factor a")
    ax.set_ylabel("Position aft of root leading edge, m")
    ax.set_title("Centres of pressure and gravity of constant-span gull wings")
    ax.legend()
    return fig


def table_figure(table: pd.DataFrame) -> plt.Figure:
    """Table 1.1 as an image: ours beside the dissertation's, with the verdict of each row."""
    rows = []
    for _, r in table.iterrows():
        rows.append([
            r["family"].replace("_", " "), f"{r['a']:g}",
            f"{r['lift_N']:.4f}", f"{r['published_lift_N']:.4f}" if np.isfinite(r["published_lift_N"]) else "—",
            f"{r['drag_N']:.4e}", f"{r['published_drag_N']:.4e}" if np.isfinite(r["published_drag_N"]) else "—",
            f"{r['lift_to_drag']:.1f}", f"{r['published_lift_to_drag']:.1f}" if np.isfinite(r["published_lift_to_drag"]) else "—",
            r["verdict"].split(":")[0],
        ])
    cols = ["wings", "a", "L (N)", "L pub.", "D (N)", "D pub.", "L/D", "L/D pub.", "verdict"]
    fig, ax = plt.subplots(figsize=(11, 0.45 * len(rows) + 1.0))
    ax.axis("off")
    tab = ax.table(cellText=rows, colLabels=cols, loc="center", cellLoc="center")
    tab.auto_set_font_size(False)
    tab.set_fontsize(8)
    tab.scale(1.0, 1.3)
    ax.set_title("Table 1.1: gull wings, AR 10, α = 3° (ours vs. dissertation)")
    return fig


def _planforms(family: str, title: str) -> Callable[[Mapping[str, pd.DataFrame]], plt.Figure]:
    return lambda d: planform_figure(d["planforms"], family, title)


def _distribution(column: str, ylabel: str, title: str) -> Callable[[Mapping[str, pd.DataFrame]], plt.Figure]:
    return lambda d: distribution_figure(d["distributions"], column, ylabel, title)


WING_FIGURES: dict[str, Callable[[Mapping[str, pd.DataFrame]], plt.Figure]] = {
    "fig_1_3_planforms_constant_span": _planforms("constant_span", "Gull wings of constant span"),
    "fig_1_4_circulation": _distribution("circulation_m2ps", "Circulation Γ, m²/s", "Circulation, AR 10, α = 3°"),
    "fig_1_5_downwash": _distribution("downwash_deg", "Downwash angle ε, deg", "Downwash angle, AR 10, α = 3°"),
    "fig_1_6_lift": _distribution("lift_per_span_Npm", "Lift per length, N/m", "Lift per unit length, AR 10, α = 3°"),
    "fig_1_7_drag": _distribution("drag_per_span_Npm", "Drag per length, N/m", "Drag per unit length, AR 10, α = 3°"),
    "fig_1_8_planforms_constant_arc": _planforms("constant_arc_length", "Gull wings of constant arc length"),
    "fig_1_9_cp_cg": lambda d: cp_cg_figure(d["cp_shift"]),
    "fig_1_table_1_1": lambda d: table_figure(d["table_1_1"]),
}


def render_wing_figure(*, name: str, inputs: Mapping[str, str], output: str) -> None:
    """Render wing-study figure ``name`` from the artifacts in ``inputs`` ({product: path})."""
    if name not in WING_FIGURES:
        raise ValueError(f"unknown wing-study figure {name!r}; expected one of {sorted(WING_FIGURES)}")
    frames = {product: read_parquet(path)[0] for product, path in inputs.items()}
    _save(WING_FIGURES[name](frames), output)


# -------------------------------------------------------------------- airfoil polars (Chapter 2)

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


def render_polar_figure(*, inputs: Mapping[str, str], output: str) -> None:
    """Render Fig. 2.3 from the polar artifacts in ``inputs`` ({airfoil key: path}).

    Legend labels are ``"<key>: <airfoil name>"`` from each artifact's metadata.
    """
    frames = {}
    for key, path in inputs.items():
        df, meta = read_parquet(path)
        name = (meta.get("extra") or {}).get("name")
        frames[f"{key}: {name}" if name and name != key else key] = df
    _save(section_lift_figure(frames), output)


# --- Chapter 2: aircraft and aerodynamic database ---------------------------------------

def aircraft_figure(aircraft_def: Mapping[str, Any], states: Mapping[str, Mapping[str, float]]) -> plt.Figure:
    """Top and side views of the ARES-C in each morph state (boom, tail incidence, wing incidence)."""
    from perchpipe import aircraft as ac_mod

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
        top.add_patch(plt.Rectangle((-half, float(xt) - 0.25 * tail_chord), 2 * half, tail_chord, fill=False, ec=color, label=label))
        # Side view: body as a thick chord line, outboard wing chord rotated by i_w, boom, tail.
        side.plot([0, wing.center_body_chord_m], [0, 0], color="k", lw=6, solid_capstyle="round", alpha=0.3)
        inc = np.radians(st.get("incidence_deg", 0.0))
        xc = wing.quarter_chord_x_m
        side.plot([xc - 0.25 * wing.root_chord_m * np.cos(inc), xc + 0.75 * wing.root_chord_m * np.cos(inc)],
                  [0.25 * wing.root_chord_m * np.sin(inc), -0.75 * wing.root_chord_m * np.sin(inc)], color=color, lw=1.5)
        side.plot([tail.hinge_x_m, float(xt)], [tail.hinge_z_m, float(zt)], color=color, lw=2, label=label)
        ti = np.radians(st.get("tail_incidence_deg", 0.0))
        side.plot([float(xt) - 0.25 * tail_chord * np.cos(ti), float(xt) + 0.75 * tail_chord * np.cos(ti)],
                  [float(zt) + 0.25 * tail_chord * np.sin(ti), float(zt) - 0.75 * tail_chord * np.sin(ti)], color=color, lw=3)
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
    base = wb[(wb["flaperon_deg"] == 0.0) & (wb["boom_deg"] == boom0)] if (wb["flaperon_deg"] == 0.0).any() else wb[wb["boom_deg"] == boom0]
    for inc in np.unique(base["incidence_deg"]):
        g = base[base["incidence_deg"] == inc].sort_values("alpha_deg")
        for ax, col in zip(axes.flat[:3], ("CL", "CD", "CM_nose")):
            ax.plot(g["alpha_deg"], g[col], label=f"$i_w$ = {inc:g}°")
    sub = wb[(wb["incidence_deg"] == 0.0) & (wb["flaperon_deg"] == 0.0)] if ((wb["incidence_deg"] == 0.0) & (wb["flaperon_deg"] == 0.0)).any() else wb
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
    "fig_2_2_aircraft": lambda d, ac: aircraft_figure(ac, {
        "cruise (θ_b −15°, θ_t 0°)": {"boom_deg": ac["nominal"]["boom_deg"], "tail_incidence_deg": ac["nominal"]["tail_incidence_deg"], "incidence_deg": 0.0},
        "perch initiation (θ_b +45°, i_w −5°)": {"boom_deg": 45.0, "tail_incidence_deg": 0.0, "incidence_deg": -5.0},
    }),
}


def render_aero_figure(*, name: str, inputs: Mapping[str, str], aircraft: Mapping[str, Any], output: str) -> None:
    """Render Chapter 2 figure ``name`` from the aero artifacts (``inputs``) and the aircraft definition."""
    if name not in AERO_FIGURES:
        raise ValueError(f"unknown aero figure {name!r}; expected one of {sorted(AERO_FIGURES)}")
    frames = {k: read_parquet(p)[0] for k, p in inputs.items()}
    _save(AERO_FIGURES[name](frames, aircraft), output)
