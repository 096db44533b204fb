"""Chapter 3 figures of the separated-flow model: Figs 3.5 (p0), 3.6 (static stall), 3.7 (hysteresis).

Each function draws frames computed by :mod:`perchpipe.flight.stall_curves` (the stage
:mod:`perchpipe.stages.stall_figures` computes them and reads no figure back) and returns a figure.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from perchpipe.report.figures.style import plt

__all__ = ["hysteresis_figure", "mixing_figure", "static_stall_figure"]

_FORM_LABELS = {
    "smooth": "smooth (logistic)",
    "atan": "atan: (3.14) as read",
    "continuous": "continuous (renormalised atan)",
}


def mixing_figure(p0: pd.DataFrame, study_form: str, marks_deg: Sequence[float]) -> plt.Figure:
    """Fig. 3.5: the steady mixing function p0(α) of (3.14) in each form (``p0``: alpha_deg,
    p0_form, p0), the study's form ``study_form`` bold, the angles ``marks_deg`` (4°, 16°, 37°) marked."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    forms = list(dict.fromkeys(p0["p0_form"]))
    forms.sort(key=lambda f: f != study_form)  # the study's first in the legend
    for i, form in enumerate(forms):
        sub = p0[p0["p0_form"] == form].sort_values("alpha_deg")
        used = form == study_form
        label = _FORM_LABELS.get(form, form) + (" [the study's p0_form]" if used else "")
        ax.plot(
            sub["alpha_deg"],
            sub["p0"],
            color="k" if used else f"C{i}",
            lw=2.2 if used else 1.3,
            ls="-" if used else ("--" if i == 1 else ":"),
            label=label,
            zorder=3 if used else 2,
        )
    for m in marks_deg:
        ax.axvline(m, color="0.5", lw=0.8, ls=":")
        ax.text(m + 0.8, 1.04, f"{m:g}°", fontsize=9, color="0.3", va="bottom", ha="left")
    ax.axhline(0.5, color="0.7", lw=0.6)
    ax.set_xlim(0.0, float(p0["alpha_deg"].max()))
    ax.set_ylim(-0.05, 1.12)
    ax.set_xlabel("Angle of attack |α|, deg (p0 is even in α)")
    ax.set_ylabel("Steady mixing state $p_0$ (1 attached, 0 separated)")
    ax.set_title("Fig. 3.5: steady mixing function, (3.14)")
    ax.legend(fontsize=8, loc="upper right", bbox_to_anchor=(1.0, 0.92))
    fig.tight_layout()
    return fig


def _static_limits(values: pd.Series, margin: float = 0.12) -> tuple[float, float]:
    lo, hi = float(values.min()), float(values.max())
    pad = margin * (hi - lo if hi > lo else 1.0)
    return lo - pad, hi + pad


def static_stall_figure(static: pd.DataFrame, database_alpha_deg: tuple[float, float]) -> plt.Figure:
    """Fig. 3.6: static C_L and C_M (about the c.g.) against α, nominal configuration.

    ``static`` as :func:`perchpipe.flight.stall_curves.static_curves` returns it: one "steady" curve per
    elevator deflection (each surface at p0 of its own angle) and the "attached" (p = 1) and "separated"
    (p = 0) references; ``database_alpha_deg`` (the attached table's α range, beyond which the attached
    loads are continued linearly) is shaded. The axes are scaled to the steady and separated curves.
    """
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    steady = static[static["state"] == "steady"]
    refs = static[static["state"] != "steady"]
    elevators = sorted(steady["elevator_deg"].unique())
    for coef, ax, name in zip(
        ("CL", "CM"), axes, ("Lift coefficient $C_L$", "Pitching-moment coefficient $C_M$ (c.g.)")
    ):
        ax.axvspan(*database_alpha_deg, color="C0", alpha=0.07, lw=0)
        for i, de in enumerate(elevators):
            sub = steady[steady["elevator_deg"] == de].sort_values("alpha_deg")
            ax.plot(sub["alpha_deg"], sub[coef], color=f"C{i}", lw=1.8, label=f"steady p = p0, δe = {de:g}°")
        for state, ls in (("attached", "--"), ("separated", ":")):
            sub = refs[refs["state"] == state].sort_values("alpha_deg")
            if len(sub):
                de = float(sub["elevator_deg"].iloc[0])
                text = "attached, p = 1" if state == "attached" else "fully separated, p = 0"
                ax.plot(sub["alpha_deg"], sub[coef], color="0.35", ls=ls, lw=1.3, label=f"{text} (δe = {de:g}°)")
        shown = pd.concat([steady[coef], refs.loc[refs["state"] == "separated", coef]])
        ax.set_ylim(*_static_limits(shown))
        ax.set_xlim(float(static["alpha_deg"].min()), float(static["alpha_deg"].max()))
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlabel("Angle of attack α, deg")
        ax.set_ylabel(name)
    axes[0].text(
        database_alpha_deg[1] + 1.0,
        axes[0].get_ylim()[0] + 0.04 * np.diff(axes[0].get_ylim())[0],
        f"shaded: the attached table's α range ({database_alpha_deg[0]:g}° to {database_alpha_deg[1]:g}°)",
        fontsize=8,
        color="C0",
    )
    axes[0].set_title("Static lift through stall")
    axes[1].set_title("Static pitching moment about the c.g.")
    axes[1].legend(fontsize=8, loc="lower left")
    fig.suptitle("Fig. 3.6: static aerodynamics of the aircraft, nominal configuration, (3.10)–(3.15)")
    fig.tight_layout()
    return fig


def _arrow(ax: plt.Axes, x: np.ndarray, y: np.ndarray, i: int, color: str, step: int = 4) -> None:
    """An arrowhead on the curve (x, y) at sample ``i``, pointing along increasing sample index."""
    j = min(i + step, len(x) - 1)
    ax.annotate(
        "",
        xy=(x[j], y[j]),
        xytext=(x[i], y[i]),
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.4, "mutation_scale": 14},
    )


def hysteresis_figure(
    loops: pd.DataFrame, static: pd.DataFrame, areas: dict[float, float], motion: tuple[float, float]
) -> plt.Figure:
    """Fig. 3.7: dynamic-stall loops of the aircraft's C_L(α) and of the wings' mixing state.

    ``loops`` as :func:`perchpipe.flight.stall_curves.hysteresis_loop` frames (one per reduced frequency,
    the last, periodic cycle), ``static`` the "steady" static curve at the same elevator (C_L and
    p_wing against α), ``areas`` ∮ C_L dα (rad) per reduced frequency, ``motion`` (α_m, Δα) in degrees.
    Arrows give the direction of travel (clockwise: more lift on the upstroke).
    """
    fig, (ax_l, ax_p) = plt.subplots(1, 2, figsize=(12, 5.4))
    a_m, d_a = motion
    window = static[(static["alpha_deg"] >= a_m - d_a - 2.0) & (static["alpha_deg"] <= a_m + d_a + 2.0)]
    window = window.sort_values("alpha_deg")
    ax_l.plot(window["alpha_deg"], window["CL"], color="k", lw=2.0, label="static (steady p = p0)")
    ax_p.plot(window["alpha_deg"], window["p_wing"], color="k", lw=2.0, label="steady $p_0$(α)")
    for i, (k, sub) in enumerate(loops.groupby("reduced_frequency", sort=True)):
        sub = sub.sort_values("phase_rad")
        x, color = sub["alpha_deg"].to_numpy(), f"C{i}"
        label = f"k = {k:g}: ∮ C_L dα = {areas.get(float(k), float('nan')):.3f} rad"
        for ax, col in ((ax_l, "CL"), (ax_p, "p_wing")):
            y = sub[col].to_numpy()
            ax.plot(x, y, color=color, lw=1.5, label=label if ax is ax_l else f"k = {k:g}")
            n = len(x)
            for frac in (0.0, 0.5):  # mid-upstroke (α = α_m rising) and mid-downstroke
                _arrow(ax, x, y, int(frac * (n - 1)), color)
    ax_l.set_xlabel("Angle of attack α, deg")
    ax_l.set_ylabel("Lift coefficient $C_L$ of the aircraft")
    ax_l.set_title(f"Lift through a pitch oscillation α = {a_m:g}° ± {d_a:g}°")
    ax_l.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    ax_p.set_xlabel("Angle of attack α, deg")
    ax_p.set_ylabel("Wings' mixing state $p_{wing}$")
    ax_p.set_title("Goman–Khrabrov state of the wings, (3.13)")
    ax_p.set_ylim(-0.05, 1.05)
    ax_p.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4)
    fig.suptitle("Fig. 3.7: dynamic-stall hysteresis (k = ωc̄/2V; arrows: direction of travel)")
    fig.tight_layout()
    return fig
