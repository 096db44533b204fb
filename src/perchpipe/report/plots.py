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

from perchpipe.tools.io import atomic_path, read_parquet  # noqa: E402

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
        rows.append(
            [
                r["family"].replace("_", " "),
                f"{r['a']:g}",
                f"{r['lift_N']:.4f}",
                f"{r['published_lift_N']:.4f}" if np.isfinite(r["published_lift_N"]) else "—",
                f"{r['drag_N']:.4e}",
                f"{r['published_drag_N']:.4e}" if np.isfinite(r["published_drag_N"]) else "—",
                f"{r['lift_to_drag']:.1f}",
                f"{r['published_lift_to_drag']:.1f}" if np.isfinite(r["published_lift_to_drag"]) else "—",
                r["verdict"].split(":")[0],
            ]
        )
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
    frames = {product: read_parquet(path, expected=f"wing_study/{product}")[0] for product, path in inputs.items()}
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
        df, meta = read_parquet(path, expected="polars")
        name = (meta.get("extra") or {}).get("name")
        frames[f"{key}: {name}" if name and name != key else key] = df
    _save(section_lift_figure(frames), output)


# --- Chapter 2: aircraft and aerodynamic database ---------------------------------------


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
        ti = np.radians(st.get("tail_incidence_deg", 0.0))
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
            "cruise (θ_b −15°, θ_t 0°)": {
                "boom_deg": ac["nominal"]["boom_deg"],
                "tail_incidence_deg": ac["nominal"]["tail_incidence_deg"],
                "incidence_deg": 0.0,
            },
            "perch initiation (θ_b +45°, i_w −5°)": {
                "boom_deg": 45.0,
                "tail_incidence_deg": 0.0,
                "incidence_deg": -5.0,
            },
        },
    ),
}


def render_aero_figure(*, name: str, inputs: Mapping[str, str], aircraft: Mapping[str, Any], output: str) -> None:
    """Render Chapter 2 figure ``name`` from the aero artifacts (``inputs``) and the aircraft definition."""
    if name not in AERO_FIGURES:
        raise ValueError(f"unknown aero figure {name!r}; expected one of {sorted(AERO_FIGURES)}")
    frames = {k: read_parquet(p, expected=f"aero/{k}")[0] for k, p in inputs.items()}
    _save(AERO_FIGURES[name](frames, aircraft), output)


# --- Chapter 2: linear stability (Figs 2.10, 2.13) ---------------------------------------

_MODE_MARKERS = {"short_period": "o", "phugoid": "s", "real_fast": "^", "real_slow": "v"}


def _mode_marker(mode: str) -> str:
    return _MODE_MARKERS.get(mode, "D")


def _root_locus(
    ax: plt.Axes,
    eig: pd.DataFrame,
    color_by: str,
    cmap: str,
    vmin: float,
    vmax: float,
    label_prefix: str = "",
    labels: bool = True,
) -> Any:
    """Scatter the roots coloured by ``color_by``, one marker per mode (o short period, s phugoid, ^ v real)."""
    sc = None
    for mode, g in eig.groupby("mode", sort=True):
        sc = ax.scatter(
            g["real_per_s"],
            g["imag_radps"],
            c=g[color_by],
            cmap=cmap,
            vmin=vmin,
            vmax=vmax,
            marker=_mode_marker(mode),
            s=22,
            edgecolors="k",
            linewidths=0.3,
        )
        if labels:  # legend entry in a neutral colour: the colour encodes ``color_by``
            ax.scatter(
                [],
                [],
                marker=_mode_marker(mode),
                s=22,
                color=plt.get_cmap(cmap)(0.6),
                edgecolors="k",
                linewidths=0.3,
                label=f"{label_prefix}{mode.replace('_', ' ')}",
            )
    ax.axvline(0.0, color="k", lw=0.8)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("Real part, 1/s")
    ax.set_ylabel("Imaginary part, rad/s")
    return sc


def _zoom_limits(ax: plt.Axes, roots: pd.DataFrame) -> None:
    if roots.empty:
        return
    re, im = roots["real_per_s"], roots["imag_radps"]
    span_re = max(float(re.max() - re.min()), 0.05)
    span_im = max(float(im.abs().max()), 0.05)
    ax.set_xlim(float(re.min()) - 0.15 * span_re, max(float(re.max()), 0.0) + 0.15 * span_re)
    ax.set_ylim(-1.15 * span_im, 1.15 * span_im)


def eigenvalues_alpha_figure(eig: pd.DataFrame, flaperon_deg: float) -> plt.Figure:
    """Fig 2.10: eigenvalues of the Eq. 17 plant over the trim sweep in α at one flaperon setting."""
    sweep = eig[(eig["source"] == "sweep") & eig["mode"].notna()]
    available = np.unique(sweep["flaperon_deg"])
    if not np.isclose(available, flaperon_deg).any():
        raise ValueError(
            f"Fig 2.10: no trimmed sweep point at flaperon {flaperon_deg:g} deg "
            f"(config stability.figure_flaperon_deg); the sweep has {available.tolist()}"
        )
    sub = sweep[np.isclose(sweep["flaperon_deg"], flaperon_deg)]
    lo, hi = float(sub["alpha_deg"].min()), float(sub["alpha_deg"].max())
    fig, (ax_all, ax_zoom) = plt.subplots(1, 2, figsize=(12, 5), layout="constrained")
    sc = _root_locus(ax_all, sub, "alpha_deg", "viridis", lo, hi)
    ax_all.set_title(f"All roots, trim α {lo:g}° to {hi:g}°, δa = {flaperon_deg:g}°")
    ax_all.legend(fontsize=8, loc="center left")
    _root_locus(ax_zoom, sub, "alpha_deg", "viridis", lo, hi, labels=False)
    slow = sub[(sub["family"] == "phugoid")]
    _zoom_limits(ax_zoom, slow)
    ax_zoom.set_title("Near the origin: phugoid")
    fig.colorbar(sc, ax=[ax_all, ax_zoom], label="Trim angle of attack α, deg")
    n_out = int(
        eig[(eig["source"] == "sweep") & eig["mode"].isna() & np.isclose(eig["flaperon_deg"], flaperon_deg)][
            "point"
        ].nunique()
    )
    fig.suptitle(
        "Fig. 2.10: longitudinal eigenvalues over the trim sweep (o short period, s phugoid, ^ v real)"
        + (f"; {n_out} untrimmable point(s) omitted" if n_out else "")
    )
    return fig


def eigenvalues_maneuvers_figure(eig: pd.DataFrame, plants: pd.DataFrame) -> plt.Figure:
    """Fig 2.13: eigenvalue migration along each morphing schedule, and ω_n, ζ of both modes against s."""
    mv = eig[(eig["source"] == "maneuver") & eig["mode"].notna()]
    pl = plants[plants["source"] == "maneuver"]
    names = list(dict.fromkeys(pl["maneuver"]))
    cmaps = ["Blues", "Oranges", "Greens", "Purples"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    twins = {"sp": axes[1, 0].twinx(), "ph": axes[1, 1].twinx()}
    for k, name in enumerate(names):
        g = mv[mv["maneuver"] == name]
        cmap = cmaps[k % len(cmaps)]
        _root_locus(axes[0, 0], g, "s", cmap, -0.4, 1.0, label_prefix=f"{name}: ")
        _root_locus(axes[0, 1], g, "s", cmap, -0.4, 1.0, labels=False)
        p = pl[pl["maneuver"] == name].sort_values("s")
        color = plt.get_cmap(cmap)(0.8)
        for ax, tag in ((axes[1, 0], "sp"), (axes[1, 1], "ph")):
            ax.plot(p["s"], p[f"{tag}_zeta"], color=color, label=f"{name}: ζ")
            twins[tag].plot(p["s"], p[f"{tag}_wn_radps"], color=color, ls="--")
    for twin in twins.values():
        twin.set_ylabel("ω_n (dashed), rad/s")
        twin.grid(False)
    axes[0, 0].set_title("All roots (colour: schedule parameter s, dark = end)")
    axes[0, 0].legend(fontsize=7, loc="upper left")
    _zoom_limits(axes[0, 1], mv[mv["family"] == "phugoid"])
    axes[0, 1].set_title("Near the origin: phugoid")
    for ax, title in ((axes[1, 0], "Short period"), (axes[1, 1], "Phugoid")):
        ax.set_xlabel("Schedule parameter s (0 start, 1 end)")
        ax.set_ylabel("Damping ratio ζ (solid)")
        ax.set_title(f"{title}: ζ and ω_n of its two roots (ζ > 1: two real roots)")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle("Fig. 2.13: eigenvalues along the morphing schedules (o short period, s phugoid, ^ v real)")
    fig.tight_layout()
    return fig


def render_stability_figure(*, name: str, inputs: Mapping[str, str], output: str, flaperon_deg: float = 5.0) -> None:
    """Render Fig. 2.10 or 2.13 (``name``) from the stability artifacts (``inputs``: eigenvalues, plants)."""
    frames = {k: read_parquet(p, expected=f"stability/{k}")[0] for k, p in inputs.items()}
    if name == "fig_2_10_eigenvalues_alpha":
        fig = eigenvalues_alpha_figure(frames["eigenvalues"], flaperon_deg)
    elif name == "fig_2_13_eigenvalues_maneuvers":
        fig = eigenvalues_maneuvers_figure(frames["eigenvalues"], frames["plants"])
    else:
        raise ValueError(
            f"unknown stability figure {name!r}; expected fig_2_10_eigenvalues_alpha or fig_2_13_eigenvalues_maneuvers"
        )
    _save(fig, output)


# --- trim and maneuver simulation (Chapter 2, Figs 2.9, 2.11, 2.12, 2.14-2.16) -------------

_MANEUVER_LABEL = {"perch_initiation": "perch initiation", "pitch_up": "pitch-up"}


def _maneuver_label(name: str) -> str:
    return _MANEUVER_LABEL.get(name, name.replace("_", " "))


def trim_sweep_figure(sweep: pd.DataFrame, optimum: Mapping[str, Mapping[str, float]]) -> plt.Figure:
    """Fig 2.9: trim δe, V, T, T/W and power against α for each flaperon; optimum α marked."""
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    panels = (
        ("elevator_deg", "Trim ruddervator δe, deg"),
        ("V_mps", "Trim speed V, m/s"),
        ("thrust_N", "Trim thrust T, N"),
        ("thrust_to_weight", "Thrust-to-weight T/W"),
        ("power_W", "Trim power T·V, W"),
    )
    ok = sweep[sweep["status"] == "trimmed"]
    for i, (flap, g) in enumerate(ok.groupby("flaperon_deg", sort=True)):
        g = g.sort_values("alpha_deg")
        color = f"C{i}"
        for ax, (col, _) in zip(axes.flat, panels):
            ax.plot(g["alpha_deg"], g[col], color=color, label=f"δa = {flap:g}°")
        best = optimum.get(f"{flap:g}")
        if best is None:
            continue
        for key, cols, marker in (
            ("alpha_min_thrust_deg", ("thrust_N", "thrust_to_weight"), "o"),
            ("alpha_min_power_deg", ("power_W",), "s"),
        ):
            row = g.iloc[int(np.argmin(np.abs(g["alpha_deg"].to_numpy() - best[key])))]
            for ax, (col, _) in zip(axes.flat, panels):
                if col in cols:
                    ax.plot(row["alpha_deg"], row[col], marker=marker, color=color, mfc="none", ms=9)
    for ax, (col, label) in zip(axes.flat, panels):
        ax.set_xlabel("Angle of attack α, deg")
        ax.set_ylabel(label)
        if col in ("thrust_N", "thrust_to_weight", "power_W") and len(ok):
            # near zero lift the trim speed, thrust and power blow up: keep the optimum readable
            low = float(ok[col].min())
            if float(ok[col].max()) > 4.0 * low > 0:
                ax.set_ylim(0.0, 4.0 * low)
                ax.set_title("(clipped at 4 × min)", fontsize=8)
    axes.flat[0].legend(fontsize=8)
    note = axes.flat[5]
    note.axis("off")
    lines = ["Optimum angles of attack", "(○ minimum thrust, □ minimum power)", ""]
    for flap, best in sorted(optimum.items(), key=lambda kv: float(kv[0])):
        lines.append(
            f"δa = {flap}°:  α(T min) = {best['alpha_min_thrust_deg']:.1f}°,  "
            f"α(P min) = {best['alpha_min_power_deg']:.1f}°,  T/W min = {best['min_thrust_to_weight']:.3f}"
        )
    untrimmed = sweep[sweep["status"] != "trimmed"]
    if len(untrimmed):
        lines += ["", f"{len(untrimmed)} point(s) not trimmed (not drawn):"]
        lines += [
            f"  α = {r.alpha_deg:g}°, δa = {r.flaperon_deg:g}°: {r.status}" for r in untrimmed.head(6).itertuples()
        ]
    note.text(0.0, 1.0, "\n".join(lines), va="top", fontsize=9, family="monospace")
    fig.suptitle("Trim in straight and level flight against α and flaperon (nominal morph state)")
    fig.tight_layout()
    return fig


def maneuver_schedules_figure(mv: pd.DataFrame) -> plt.Figure:
    """Fig 2.11: the commanded morphing parameters along the schedule parameter s."""
    cols = (
        ("alpha_deg", "Fuselage α, deg"),
        ("incidence_deg", "Wing incidence $i_w$, deg"),
        ("boom_deg", "Tail boom θ_b, deg (down +)"),
        ("tail_incidence_deg", "Tail incidence θ_t, deg"),
        ("flaperon_deg", "Flaperon δa, deg"),
    )
    fig, axes = plt.subplots(1, len(cols), figsize=(16, 3.6))
    for i, (name, g) in enumerate(mv.groupby("maneuver", sort=False)):
        g = g.sort_values("s")
        for ax, (col, _) in zip(axes, cols):
            ax.plot(g["s"], g[col], color=f"C{i}", ls=("-", "--", ":")[i % 3], label=_maneuver_label(name))
    for ax, (_, label) in zip(axes, cols):
        ax.set_xlabel("Schedule parameter s")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=8)
    fig.suptitle("Morphing schedules of the maneuvers (quasi-static trim sequences)")
    fig.tight_layout()
    return fig


def maneuver_trim_figure(mv: pd.DataFrame) -> plt.Figure:
    """Fig 2.12: trim ruddervator, speed and thrust-to-weight along each schedule."""
    cols = (("elevator_deg", "Trim ruddervator δe, deg"), ("V_mps", "Trim speed V, m/s"), ("thrust_to_weight", "T/W"))
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for i, (name, g) in enumerate(mv.groupby("maneuver", sort=False)):
        g = g.sort_values("s")
        ok = g["status"] == "trimmed"
        for ax, (col, _) in zip(axes, cols):
            ax.plot(g["s"], g[col].where(ok), color=f"C{i}", label=_maneuver_label(name))
            if (~ok).any():
                ax.plot(g["s"][~ok], g[col][~ok], "x", color=f"C{i}", label=f"{_maneuver_label(name)}: not trimmed")
    for ax, (_, label) in zip(axes, cols):
        ax.set_xlabel("Schedule parameter s")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=8)
    fig.suptitle("Trim along the maneuver schedules")
    fig.tight_layout()
    return fig


def _run_label(name: str, meta: Mapping[str, Any]) -> str:
    """Legend label of a simulation case; says so when the run failed or left the database."""
    extra = meta.get("extra", {})
    label = _maneuver_label(name)
    if extra.get("status", "completed") != "completed":
        label += f" [{extra.get('status')}: stopped at t = {extra.get('t_reached_s', float('nan')):.3g} s]"
    if extra.get("left_database"):
        label += f" [left the aero database at t = {extra.get('t_left_database_s', float('nan')):.3g} s]"
    return label


def _window(ax: plt.Axes, meta: Mapping[str, Any]) -> None:
    cfg = meta.get("config", {}).get("simulation", {})
    if "t_start_s" in cfg and "t_end_s" in cfg:
        ax.axvspan(cfg["t_start_s"], cfg["t_end_s"], color="0.9", zorder=0)


def _outside(ax: plt.Axes, df: pd.DataFrame, xcol: str, ycol: str) -> None:
    out = ~df["in_database"].astype(bool)
    if out.any():
        ax.plot(df[xcol][out], df[ycol][out], ".", color="red", ms=3, zorder=5)


def simulation_position_figure(runs: Mapping[str, tuple[pd.DataFrame, Mapping[str, Any]]]) -> plt.Figure:
    """Fig 2.14: altitude against distance for each maneuver (markers: command start and end)."""
    fig, ax = plt.subplots(figsize=(10, 4))
    for i, (name, (df, meta)) in enumerate(runs.items()):
        ax.plot(df["x_m"], df["h_m"], color=f"C{i}", label=_run_label(name, meta))
        cfg = meta.get("config", {}).get("simulation", {})
        for key, marker in (("t_start_s", "o"), ("t_end_s", "s")):
            if key in cfg and len(df):
                k = int(np.argmin(np.abs(df["t_s"].to_numpy() - cfg[key])))
                ax.plot(df["x_m"].iloc[k], df["h_m"].iloc[k], marker=marker, color=f"C{i}", mfc="none", ms=8)
        _outside(ax, df, "x_m", "h_m")
    ax.set_xlabel("Distance x, m")
    ax.set_ylabel("Altitude h, m")
    ax.set_title("Maneuver trajectories (○ command starts, □ command ends; red: outside the aero database)")
    ax.legend(fontsize=8)
    return fig


def _time_history_figure(
    runs: Mapping[str, tuple[pd.DataFrame, Mapping[str, Any]]],
    columns: tuple[str, str],
    ylabels: tuple[str, str],
    title: str,
    label: Callable[[str, Mapping[str, Any]], str],
    mark_outside: tuple[bool, bool],
) -> plt.Figure:
    """Two stacked time histories of every run, with the command window shaded."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for i, (name, (df, meta)) in enumerate(runs.items()):
        for k, (ax, col) in enumerate(zip(axes, columns)):
            ax.plot(df["t_s"], df[col], color=f"C{i}", label=label(name, meta) if k == 0 else None)
            if mark_outside[k]:
                _outside(ax, df, "t_s", col)
    for ax, ylabel in zip(axes, ylabels):
        if runs:
            _window(ax, next(iter(runs.values()))[1])
        ax.set_ylabel(ylabel)
    axes[1].set_xlabel("Time t, s (shaded: command window)")
    axes[0].legend(fontsize=8)
    axes[0].set_title(title)
    fig.tight_layout()
    return fig


def simulation_velocity_figure(runs: Mapping[str, tuple[pd.DataFrame, Mapping[str, Any]]]) -> plt.Figure:
    """Fig 2.15: airspeed and flight-path angle against time."""
    return _time_history_figure(
        runs,
        ("V_mps", "gamma_deg"),
        ("Airspeed V, m/s", "Flight-path angle γ, deg"),
        "Speed and flight-path angle during the maneuvers",
        _run_label,
        (True, True),
    )


def _alpha_label(name: str, meta: Mapping[str, Any]) -> str:
    label = _run_label(name, meta)
    extra = meta.get("extra", {})
    if extra.get("peak_alpha_deg") is not None:
        label += f" (peak α {extra['peak_alpha_deg']:.2f}° at {extra['t_peak_alpha_s']:.1f} s, final {extra['final_alpha_deg']:.2f}°)"
    return label


def simulation_alpha_figure(runs: Mapping[str, tuple[pd.DataFrame, Mapping[str, Any]]]) -> plt.Figure:
    """Fig 2.16: angle of attack against time, with the commanded ruddervator."""
    return _time_history_figure(
        runs,
        ("alpha_deg", "elevator_deg"),
        ("Angle of attack α, deg", "Commanded ruddervator δe, deg"),
        "Angle of attack and the open-loop ruddervator command",
        _alpha_label,
        (True, False),
    )


TRIM_FIGURES: dict[str, Callable[[Mapping[str, tuple[pd.DataFrame, Mapping[str, Any]]]], plt.Figure]] = {
    "fig_2_9_trim_sweep": lambda d: trim_sweep_figure(d["sweep"][0], d["sweep"][1]["extra"].get("optimum", {})),
    "fig_2_11_maneuver_schedules": lambda d: maneuver_schedules_figure(d["maneuvers"][0]),
    "fig_2_12_maneuver_trim": lambda d: maneuver_trim_figure(d["maneuvers"][0]),
}

SIMULATION_FIGURES: dict[str, Callable[[Mapping[str, tuple[pd.DataFrame, Mapping[str, Any]]]], plt.Figure]] = {
    "fig_2_14_position": simulation_position_figure,
    "fig_2_15_velocity": simulation_velocity_figure,
    "fig_2_16_alpha": simulation_alpha_figure,
}


def render_trim_figure(*, name: str, inputs: Mapping[str, str], output: str) -> None:
    """Render trim figure ``name`` (Figs 2.9, 2.11, 2.12) from ``inputs`` ({"sweep"|"maneuvers": path})."""
    if name not in TRIM_FIGURES:
        raise ValueError(f"unknown trim figure {name!r}; expected one of {sorted(TRIM_FIGURES)}")
    _save(TRIM_FIGURES[name]({k: read_parquet(p, expected=f"trim/{k}") for k, p in inputs.items()}), output)


def render_simulation_figure(*, name: str, inputs: Mapping[str, str], output: str) -> None:
    """Render simulation figure ``name`` (Figs 2.14-2.16) from ``inputs`` ({case: path})."""
    if name not in SIMULATION_FIGURES:
        raise ValueError(f"unknown simulation figure {name!r}; expected one of {sorted(SIMULATION_FIGURES)}")
    _save(SIMULATION_FIGURES[name]({k: read_parquet(p, expected="simulation") for k, p in inputs.items()}), output)


# --- Chapter 3: perching trajectory optimisation (Figs 3.9-3.23) ---------------------------
#
# Every figure reads results/trajectories/summary.parquet (one row per case) and the case files
# results/trajectories/{name}.parquet (time histories, dive then climb, perch at the origin, all
# nondimensional: lengths in l = 2m/(ρS), times in √(l/g)). A "case" below is the pair
# (summary row, time-history frame). Cases are chosen from the sweeps about the config's
# baseline (perchpipe.stages.trajectory.cases), not from the summary's ``group`` alone, because a case
# belongs to one group even when it is also the baseline of another sweep.

import logging  # noqa: E402
from collections.abc import Sequence  # noqa: E402

from matplotlib.collections import LineCollection  # noqa: E402

_log = logging.getLogger(__name__)

#: A trajectory case as the figures see it: its summary row and its time-history frame.
TrajectoryCase = tuple[pd.Series, pd.DataFrame]

#: Legend order of the c.g. cases.
_CG_ORDER = ("stable", "neutral", "unstable")
_KIND_ORDER = ("point_mass", "conventional", "morphing")
_KIND_LABEL = {"point_mass": "point mass", "conventional": "conventional", "morphing": "morphing"}
_NO_CASES = "no cases of this group in the config"
_FAILED_COLOR = "0.55"
#: Attitude glyphs: how many along each trajectory, and their length as a fraction of the axis span.
ATTITUDE_SAMPLES = 8
ATTITUDE_LENGTH = 0.05


def _baseline(summary_meta: Mapping[str, Any], paths: Mapping[str, Path]) -> dict[str, float]:
    """The sweeps' baseline (config ``trajectories.baseline``) from the summary's or a case's metadata."""
    metas = [summary_meta]
    if paths:
        metas.append(read_parquet(next(iter(paths.values())), expected="trajectories/case")[1])
    for meta in metas:
        base = (meta.get("config") or {}).get("trajectories", {}).get("baseline")
        if base:
            return {k: float(base[k]) for k in ("thrust_to_weight", "alpha_max_deg", "final_speed")}
    raise ValueError("trajectory figures: no config trajectories.baseline in the metadata of the summary or the cases")


class TrajectoryArtifacts:
    """The study's summary and case files; a case's frame is read once, when a figure needs it.

    ``cases`` are the paths of the case files; a file's stem is the case name of its summary row.
    """

    def __init__(self, summary: str | Path, cases: Sequence[str | Path]) -> None:
        frame, meta = read_parquet(summary, expected="trajectories/summary")
        self.paths: dict[str, Path] = {Path(p).stem: Path(p) for p in cases}
        self.baseline = _baseline(meta, self.paths)
        frame = frame.copy()
        frame["success"] = frame["success"].astype("boolean").fillna(False).astype(bool)
        frame["status"] = frame["status"].fillna("unknown").astype(str)
        self.summary = frame
        self._frames: dict[str, pd.DataFrame] = {}

    def frame(self, name: str) -> pd.DataFrame:
        """Time histories of case ``name``."""
        if name not in self._frames:
            self._frames[name] = read_parquet(self.paths[name], expected="trajectories/case")[0]
        return self._frames[name]

    def select(self, kinds: str | Sequence[str], sweep: str) -> list[TrajectoryCase]:
        """Cases of ``kinds`` in ``sweep``, in legend order.

        ``sweep`` is ``"alpha_max"`` (baseline T/W and final speed), ``"thrust"`` (baseline α_max
        and final speed; aircraft at the neutral c.g.), ``"cg"`` (baseline T/W, α_max and final
        speed) or ``"baseline"`` (the neutral-c.g. case of the ``cg`` group of each kind).
        """
        kinds = (kinds,) if isinstance(kinds, str) else tuple(kinds)
        s, b = self.summary, self.baseline

        def near(column: str) -> pd.Series:
            return pd.Series(np.isclose(s[column].astype(float), b[column]), index=s.index)

        mask = s["kind"].isin(kinds)
        if sweep == "alpha_max":
            mask &= (
                near("thrust_to_weight") & near("final_speed") & ((s["kind"] == "point_mass") | (s["cg"] == "neutral"))
            )
            order = s["alpha_max_deg"].astype(float)
        elif sweep == "thrust":
            mask &= near("alpha_max_deg") & near("final_speed") & ((s["kind"] == "point_mass") | (s["cg"] == "neutral"))
            order = s["thrust_to_weight"].astype(float)
        elif sweep == "cg":
            mask &= near("thrust_to_weight") & near("alpha_max_deg") & near("final_speed")
            order = s["cg"].map({cg: i for i, cg in enumerate(_CG_ORDER)}).astype(float).fillna(len(_CG_ORDER))
        elif sweep == "baseline":
            mask &= (s["group"] == "cg") & (s["cg"] == "neutral")
            order = pd.Series(0.0, index=s.index)
        else:
            raise ValueError(f"unknown trajectory sweep {sweep!r}")
        rank = s["kind"].map({k: i for i, k in enumerate(_KIND_ORDER)}).astype(float)
        sub = s[mask].assign(_kind_rank=rank[mask], _order=order[mask]).sort_values(["_kind_rank", "_order", "name"])
        missing = ~sub["name"].isin(list(self.paths))
        if missing.any():
            _log.warning("trajectory figures: no case file for %s; not drawn", ", ".join(sub["name"][missing]))
        sub = sub[~missing].drop(columns=["_kind_rank", "_order"])
        return [(row, self.frame(row["name"])) for _, row in sub.iterrows()]


def _case_label(row: pd.Series, sweep: str) -> str:
    """Legend text of a case in ``sweep``; an unsolved case says so with its solver status."""
    if sweep == "alpha_max":
        text = f"α_max = {float(row['alpha_max_deg']):g}°"
    elif sweep == "thrust":
        text = f"T/W_max = {float(row['thrust_to_weight']):g}"
    elif sweep == "cg":
        text = f"c.g. {row['cg']}"
    else:
        text = _KIND_LABEL.get(row["kind"], str(row["kind"]))
    if not row["success"]:
        text += f" (not solved: {row['status']})"
    return text


def _case_style(i: int, row: pd.Series, sweep: str) -> dict[str, Any]:
    """Line style of the ``i``-th case: colour C``i``, or grey and dashed when the case was not solved."""
    if row["success"]:
        return {"color": f"C{i}", "ls": "-", "lw": 1.6, "label": _case_label(row, sweep)}
    return {"color": _FAILED_COLOR, "ls": "--", "lw": 1.2, "label": _case_label(row, sweep)}


def _phases(frame: pd.DataFrame, phases: Sequence[str]) -> pd.DataFrame:
    """Rows of ``frame`` in ``phases`` (all rows if the frame has no ``phase`` column)."""
    return frame[frame["phase"].isin(list(phases))] if "phase" in frame else frame


def _no_cases(ax: plt.Axes) -> None:
    ax.text(0.5, 0.5, _NO_CASES, transform=ax.transAxes, ha="center", va="center", fontsize=11, color="0.3")


def draw_attitude(
    ax: plt.Axes, part: pd.DataFrame, *, length: float, color: Any, samples: int = ATTITUDE_SAMPLES
) -> None:
    """Draw the aircraft's attitude along a trajectory (Figs 3.15, 3.20, 3.22).

    At ``samples`` points evenly spaced in arc length along (x, h), a segment of ``length``
    centred on the point and inclined at the pitch attitude θ (``theta_rad``), with a dot at
    the nose. Needs equal axis scales to show θ true.
    """
    x, h, theta = (part[c].to_numpy(dtype=float) for c in ("x", "h", "theta_rad"))
    ok = np.isfinite(x) & np.isfinite(h) & np.isfinite(theta)
    x, h, theta = x[ok], h[ok], theta[ok]
    if x.size < 2:
        return
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(h)))])
    if s[-1] <= 0.0:
        return
    at = np.linspace(0.0, s[-1], samples)
    centre = np.column_stack([np.interp(at, s, x), np.interp(at, s, h)])
    th = np.interp(at, s, np.unwrap(theta))
    half = 0.5 * length * np.column_stack([np.cos(th), np.sin(th)])
    ax.add_collection(
        LineCollection(
            np.stack([centre - half, centre + half], axis=1), colors=[color], linewidths=2.5, capstyle="round", zorder=4
        )
    )
    ax.plot(*(centre + half).T, ".", color=color, ms=5, zorder=5)


def trajectory_xh_axes(
    ax: plt.Axes,
    cases: Sequence[TrajectoryCase],
    sweep: str,
    *,
    phases: Sequence[str] = ("climb",),
    attitude: bool = False,
) -> None:
    """Altitude against distance of each case, equal scales, the perch at the origin.

    Shared by Figs 3.9, 3.11, 3.13-3.16, 3.18, 3.20 and 3.22. With both phases, an open circle
    marks the bottom of the dive (the start of the climb); with ``attitude`` the pitch attitude
    is drawn at intervals (:func:`draw_attitude`). Unsolved cases are grey and dashed.
    """
    ax.set_xlabel("Distance, x/l")
    ax.set_ylabel("Altitude, h/l")
    ax.set_aspect("equal", adjustable="datalim")
    if not cases:
        _no_cases(ax)
        return
    drawn: list[tuple[pd.DataFrame, str]] = []
    for i, (row, frame) in enumerate(cases):
        part = _phases(frame, phases)
        style = _case_style(i, row, sweep)
        dive_failed = "dive" in phases and "phase" in part and not bool(row.get("dive_success", True))
        if dive_failed:  # an unconverged dive is IPOPT's last iterate, not a trajectory: dotted
            dv = part[part["phase"] == "dive"]
            ax.plot(
                dv["x"],
                dv["h"],
                color=style["color"],
                ls=":",
                lw=1.0,
                alpha=0.7,
                label=f"{style['label']}: dive not solved ({row.get('dive_status')})",
            )
            rest = part[part["phase"] != "dive"]
            ax.plot(rest["x"], rest["h"], **style)
        else:
            ax.plot(part["x"], part["h"], **style)
        if len(phases) > 1 and "phase" in part:
            dive = part[part["phase"] == "dive"]
            if len(dive) and (part["phase"] == "climb").any():
                ax.plot(dive["x"].iloc[-1], dive["h"].iloc[-1], "o", mfc="none", color=style["color"], ms=6)
        drawn.append((part, style["color"]))
    ax.plot([0.0], [0.0], "k*", ms=11, ls="none", label="perch", zorder=6)
    if attitude:
        xs = np.concatenate([p["x"].to_numpy(dtype=float) for p, _ in drawn] + [[0.0]])
        hs = np.concatenate([p["h"].to_numpy(dtype=float) for p, _ in drawn] + [[0.0]])
        span = max(float(np.nanmax(xs) - np.nanmin(xs)), float(np.nanmax(hs) - np.nanmin(hs))) or 1.0
        for part, color in drawn:
            draw_attitude(ax, part, length=ATTITUDE_LENGTH * span, color=color)
    ax.legend(fontsize=8)


def trajectory_xh_figure(
    cases: Sequence[TrajectoryCase],
    sweep: str,
    title: str,
    *,
    phases: Sequence[str] = ("climb",),
    attitude: bool = False,
) -> plt.Figure:
    """One x–h panel (Figs 3.9, 3.11, 3.13-3.16, 3.18, 3.20, 3.22): see :func:`trajectory_xh_axes`."""
    fig, ax = plt.subplots(figsize=(10, 5))
    trajectory_xh_axes(ax, cases, sweep, phases=phases, attitude=attitude)
    ax.set_title(title)
    return fig


def trajectory_history_figure(
    cases: Sequence[TrajectoryCase],
    sweep: str,
    panels: Sequence[tuple[str, str, bool]],
    title: str,
    *,
    phase: str = "climb",
) -> plt.Figure:
    """Stacked time histories of one phase (Figs 3.10, 3.12, 3.17, 3.19, 3.21).

    ``panels`` are ``(column, y label, in degrees)``; time is counted from the start of
    ``phase`` in √(l/g). Unsolved cases are grey and dashed.
    """
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.7 * len(panels) + 0.9), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for i, (row, frame) in enumerate(cases):
        part = _phases(frame, (phase,))
        t = part["t"].to_numpy(dtype=float)
        t = t - t[0] if t.size else t
        style = _case_style(i, row, sweep)
        for k, (ax, (column, _, degrees)) in enumerate(zip(axes, panels)):
            y = part[column].to_numpy(dtype=float) if column in part else np.full(t.shape, np.nan)
            ax.plot(t, np.degrees(y) if degrees else y, **{**style, "label": style["label"] if k == 0 else None})
    for ax, (_, ylabel, _) in zip(axes, panels):
        ax.set_ylabel(ylabel)
        if not cases:
            _no_cases(ax)
    axes[-1].set_xlabel(f"Time from the start of the {phase}, t/√(l/g)")
    if cases:
        axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def elevator_authority_figure(cases: Sequence[TrajectoryCase], title: str) -> plt.Figure:
    """Fig. 3.23: ΔC_M available from full up and full down elevator along the manoeuvre.

    Abscissa: normalised progress t/t_total over dive and climb (0 start of the dive, 1 the
    perch); a dotted line in the case's colour marks the start of the climb.
    """
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4), sharey=True)
    for i, (row, frame) in enumerate(cases):
        t = frame["t"].to_numpy(dtype=float)
        duration = t[-1] - t[0] if t.size > 1 else 0.0
        progress = (t - t[0]) / duration if duration > 0 else np.zeros_like(t)
        style = _case_style(i, row, "baseline")
        climb = np.flatnonzero(frame["phase"].to_numpy() == "climb") if "phase" in frame else np.array([], dtype=int)
        for ax, column in zip(axes, ("dCM_up", "dCM_down")):
            y = frame[column].to_numpy(dtype=float) if column in frame else np.full(t.shape, np.nan)
            ax.plot(progress, y, **style)
            if climb.size and climb[0] > 0:
                ax.axvline(progress[climb[0]], color=style["color"], ls=":", lw=0.9)
    for ax, text in zip(axes, ("Full up elevator", "Full down elevator")):
        ax.set_title(text)
        ax.set_xlabel("Manoeuvre progress, t/t_total (dive + climb)")
        ax.set_ylabel("ΔC_M available")
        ax.set_xlim(0.0, 1.0)
        ax.axhline(0.0, color="k", lw=0.5)
        if cases:
            ax.legend(fontsize=8)
        else:
            _no_cases(ax)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def fig_3_8(family: Sequence[Mapping[str, Any]], title: str) -> plt.Figure:
    """Fig. 3.8 (spec §3.5): climbs flown with the optimum's open-loop controls from scaled start speeds.

    ``family`` is a point-mass case's ``start_speed_family`` metadata
    (:func:`perchpipe.stages.trajectory.start_speed_family`): per run the factor V0/V*, V0, how it
    ended and the histories x, h, V. x–h with equal scales, the perch at the origin, a
    triangle at each run's least speed; V* solid, the others dashed.
    """
    fig, ax = plt.subplots(figsize=(10, 5))
    ax.set_xlabel("Distance, x/l")
    ax.set_ylabel("Altitude, h/l")
    ax.set_aspect("equal", adjustable="datalim")
    if not family:
        _no_cases(ax)
    for i, run in enumerate(sorted(family, key=lambda r: float(r["factor"]))):
        x, h, V = (np.asarray(run[k], dtype=float) for k in ("x", "h", "V"))
        f = float(run["factor"])
        ls = "-" if np.isclose(f, 1.0) else "--"
        name = "V*" if np.isclose(f, 1.0) else f"{f:g} V*"
        (line,) = ax.plot(
            x, h, ls=ls, lw=1.6, color=f"C{i}", label=f"V0 = {name} = {float(run['V0']):.3g} (ends: {run['end']})"
        )
        k = int(run["i_min_speed"])
        ax.plot(x[k], h[k], "v", color=line.get_color(), ms=7)
        ax.plot(x[0], h[0], "o", mfc="none", color=line.get_color(), ms=6)
    ax.plot([0.0], [0.0], "k*", ms=11, ls="none", label="perch", zorder=6)
    ax.plot([], [], "kv", ls="none", label="least speed")
    ax.legend(fontsize=8)
    ax.set_title(title)
    return fig


def _fig_3_8_from(d: TrajectoryArtifacts) -> plt.Figure:
    """Fig. 3.8 from the baseline point-mass case (baseline T/W, α_max and V_f): its metadata's
    ``start_speed_family``; an unsolved or absent case gives an empty figure with a note."""
    cases = [(row, frame) for row, frame in d.select("point_mass", "cg") if row["success"]]
    title = f"Fig. 3.8: point-mass climb with the optimal controls from varying V0 ({_baseline_text(d.baseline)})"
    if not cases:
        return fig_3_8([], title)
    name = cases[0][0]["name"]
    extra = read_parquet(d.paths[name], expected="trajectories/case")[1].get("extra", {})
    if "start_speed_family" not in extra:
        raise ValueError(
            f"Fig. 3.8: case file {d.paths[name]} has no start_speed_family metadata (written by an "
            "older perchpipe.stages.trajectory; re-run rule trajectory)"
        )
    return fig_3_8(extra["start_speed_family"], title)


_ALPHA_PANEL = ("alpha_rad", "Angle of attack α, deg", True)
_MORPH_PANELS = (
    ("incidence_rad", "Wing incidence $i_w$, deg", True),
    ("boom_rad", "Tail boom θ_b, deg", True),
    ("tail_incidence_rad", "Tail incidence θ_t, deg", True),
)
_FULL = ("dive", "climb")


def _baseline_text(b: Mapping[str, float]) -> str:
    return f"T/W_max = {b['thrust_to_weight']:g}, α_max = {b['alpha_max_deg']:g}°, V_f = {b['final_speed']:g}"


#: Renderer of each Chapter 3 figure (the figure number is in each title).
_TRAJECTORY_RENDERERS: dict[str, Callable[[TrajectoryArtifacts], plt.Figure]] = {
    "fig_3_3_conventional_alpha_max": lambda d: trajectory_xh_figure(
        d.select("conventional", "alpha_max"),
        "alpha_max",
        f"Fig. 3.3: full perching trajectories of the conventional aircraft, several α_max "
        f"(T/W_max = {d.baseline['thrust_to_weight']:g}, c.g. neutral; ○ bottom of the dive)",
        phases=_FULL,
        attitude=True,
    ),
    "fig_3_8_point_mass_start_speed": _fig_3_8_from,
    "fig_3_9_point_mass_alpha_max": lambda d: trajectory_xh_figure(
        d.select("point_mass", "alpha_max"),
        "alpha_max",
        f"Fig. 3.9: point-mass climbs for several α_max (T/W_max = {d.baseline['thrust_to_weight']:g})",
    ),
    "fig_3_10_point_mass_alpha_max_histories": lambda d: trajectory_history_figure(
        d.select("point_mass", "alpha_max"),
        "alpha_max",
        [_ALPHA_PANEL],
        "Fig. 3.10: angle of attack during the point-mass climbs, several α_max",
    ),
    "fig_3_11_point_mass_thrust": lambda d: trajectory_xh_figure(
        d.select("point_mass", "thrust"),
        "thrust",
        f"Fig. 3.11: point-mass climbs for several T/W_max (α_max = {d.baseline['alpha_max_deg']:g}°)",
    ),
    "fig_3_12_point_mass_thrust_histories": lambda d: trajectory_history_figure(
        d.select("point_mass", "thrust"),
        "thrust",
        [_ALPHA_PANEL, ("thrust_to_weight", "Thrust-to-weight T/W", False)],
        "Fig. 3.12: angle of attack and thrust during the point-mass climbs, several T/W_max",
    ),
    "fig_3_13_point_mass_full": lambda d: trajectory_xh_figure(
        d.select("point_mass", "thrust"),
        "thrust",
        "Fig. 3.13: full point-mass trajectories, dive and climb (○ bottom of the dive)",
        phases=_FULL,
    ),
    "fig_3_14_conventional_thrust": lambda d: trajectory_xh_figure(
        d.select("conventional", "thrust"),
        "thrust",
        "Fig. 3.14: conventional aircraft climbs, several T/W_max (c.g. neutral)",
    ),
    "fig_3_15_conventional_full": lambda d: trajectory_xh_figure(
        d.select("conventional", "thrust"),
        "thrust",
        "Fig. 3.15: conventional aircraft, full trajectories with attitude (○ bottom of the dive)",
        phases=_FULL,
        attitude=True,
    ),
    "fig_3_16_conventional_cg": lambda d: trajectory_xh_figure(
        d.select("conventional", "cg"),
        "cg",
        f"Fig. 3.16: conventional aircraft climbs, c.g. positions ({_baseline_text(d.baseline)})",
    ),
    "fig_3_17_conventional_cg_histories": lambda d: trajectory_history_figure(
        d.select("conventional", "cg"),
        "cg",
        [("elevator_rad", "Elevator δe, deg", True), _ALPHA_PANEL],
        "Fig. 3.17: elevator and angle of attack during the conventional climbs, c.g. positions",
    ),
    "fig_3_18_morphing_cg": lambda d: trajectory_xh_figure(
        d.select("morphing", "cg"),
        "cg",
        f"Fig. 3.18: morphing aircraft climbs, c.g. positions ({_baseline_text(d.baseline)})",
    ),
    "fig_3_19_morphing_climb_histories": lambda d: trajectory_history_figure(
        d.select("morphing", "cg"),
        "cg",
        _MORPH_PANELS,
        "Fig. 3.19: morphing parameters during the climb, c.g. positions",
    ),
    "fig_3_20_morphing_full": lambda d: trajectory_xh_figure(
        d.select("morphing", "thrust"),
        "thrust",
        "Fig. 3.20: morphing aircraft, full trajectories with attitude (○ bottom of the dive)",
        phases=_FULL,
        attitude=True,
    ),
    "fig_3_21_morphing_dive_histories": lambda d: trajectory_history_figure(
        d.select("morphing", "thrust"),
        "thrust",
        _MORPH_PANELS,
        "Fig. 3.21: morphing parameters during the dive, several T/W_max (c.g. neutral)",
        phase="dive",
    ),
    "fig_3_22_fixed_vs_morphing": lambda d: trajectory_xh_figure(
        d.select(("conventional", "morphing"), "baseline"),
        "baseline",
        f"Fig. 3.22: conventional and morphing aircraft, c.g. neutral ({_baseline_text(d.baseline)})",
        phases=_FULL,
        attitude=True,
    ),
    "fig_3_23_elevator_authority": lambda d: elevator_authority_figure(
        d.select(("conventional", "morphing"), "baseline"),
        "Fig. 3.23: pitching moment available from the elevator, conventional and morphing, c.g. neutral",
    ),
}

#: Names of the Chapter 3 figures (results/figures/{name}.png), Figs 3.3 and 3.8-3.23.
TRAJECTORY_FIGURES: list[str] = list(_TRAJECTORY_RENDERERS)


def trajectory_figure(fig: str, *, summary: str, cases: list[str], output: str) -> None:
    """Render Chapter 3 figure ``fig`` (Figs 3.3, 3.8-3.23, one of :data:`TRAJECTORY_FIGURES`) to ``output``.

    ``summary`` is results/trajectories/summary.parquet, ``cases`` the case files
    (results/trajectories/{name}.parquet). A figure whose sweep has no case in the config is
    drawn empty with a note; unsolved cases are drawn grey and dashed.
    """
    if fig not in _TRAJECTORY_RENDERERS:
        raise ValueError(f"unknown trajectory figure {fig!r}; expected one of {TRAJECTORY_FIGURES}")
    _save(_TRAJECTORY_RENDERERS[fig](TrajectoryArtifacts(summary, cases)), output)
