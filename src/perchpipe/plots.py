"""Figures regenerated from the Parquet artifacts (one function per dissertation figure).

Every renderer reads only artifacts, never recomputes physics, and writes its
PNG atomically. Entry point for the ``figures_*`` rules:
:func:`render_wing_figure`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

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
