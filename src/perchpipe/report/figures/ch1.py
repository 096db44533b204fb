"""Chapter 1 figures: the gull-wing lifting-line study (Figs 1.3-1.9 and Table 1.1 as an image).

Each function takes the wing-study frames and returns a figure; :data:`WING_FIGURES` maps a
figure name to its renderer over ``{product: frame}``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import pandas as pd

from perchpipe.report.figures.style import plt


def _curves(df: pd.DataFrame, family: str) -> list[tuple[float, pd.DataFrame]]:
    """(a, rows sorted by y) for each curvature factor of one wing family."""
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
    """Renderer of the planforms of one family."""
    return lambda d: planform_figure(d["planforms"], family, title)


def _distribution(column: str, ylabel: str, title: str) -> Callable[[Mapping[str, pd.DataFrame]], plt.Figure]:
    """Renderer of one spanwise distribution."""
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
