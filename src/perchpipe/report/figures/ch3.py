"""Chapter 3 figures: perching trajectory optimisation (Figs 3.3 and 3.8-3.23).

A figure draws the study's cases: a case is the pair (summary row, time-history frame) of
``results/trajectories/summary.parquet`` and ``results/trajectories/{name}.parquet`` (dive then
climb, perch at the origin, all nondimensional: lengths in l = 2m/(ρS), times in √(l/g)).
Cases are chosen from the sweeps about the config's baseline (:func:`select_cases`), not from
the summary's ``group`` alone, because a case belongs to one group even when it is also the
baseline of another sweep. The renderers of :data:`TRAJECTORY_RENDERERS` take any
:class:`TrajectoryData` (:class:`perchpipe.stages.figures.TrajectoryArtifacts` reads it from the
artifacts).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import pandas as pd
from matplotlib.collections import LineCollection

from perchpipe.report.figures.names import TRAJECTORY_FIGURES
from perchpipe.report.figures.style import plt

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


class TrajectoryData(Protocol):
    """The study's trajectory cases as the renderers see them."""

    #: The sweeps' baseline: ``thrust_to_weight``, ``alpha_max_deg``, ``final_speed``.
    baseline: Mapping[str, float]
    #: Case name -> its case file (named in error messages).
    paths: Mapping[str, Path]

    def select(self, kinds: str | Sequence[str], sweep: str) -> list[TrajectoryCase]:
        """Cases of ``kinds`` in ``sweep``, in legend order (:func:`select_cases`)."""
        ...

    def case_extra(self, name: str) -> Mapping[str, Any]:
        """The ``extra`` metadata of case ``name``'s file."""
        ...


def select_cases(
    summary: pd.DataFrame, baseline: Mapping[str, float], kinds: str | Sequence[str], sweep: str
) -> pd.DataFrame:
    """Summary rows of ``kinds`` in ``sweep``, in legend order (kind, then the sweep's value, then name).

    ``sweep`` is ``"alpha_max"`` (baseline T/W and final speed), ``"thrust"`` (baseline α_max
    and final speed; aircraft at the neutral c.g.), ``"cg"`` (baseline T/W, α_max and final
    speed) or ``"baseline"`` (the neutral-c.g. case of the ``cg`` group of each kind).
    """
    kinds = (kinds,) if isinstance(kinds, str) else tuple(kinds)
    s, b = summary, baseline

    def near(column: str) -> pd.Series:
        return pd.Series(np.isclose(s[column].astype(float), b[column]), index=s.index)

    mask = s["kind"].isin(kinds)
    if sweep == "alpha_max":
        mask &= near("thrust_to_weight") & near("final_speed") & ((s["kind"] == "point_mass") | (s["cg"] == "neutral"))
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
    return sub.drop(columns=["_kind_rank", "_order"])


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
    """Write the no-cases note in the middle of ``ax``."""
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
    """Fig. 3.8: climbs flown with the optimum's open-loop controls from scaled start speeds.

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


def _fig_3_8_from(d: TrajectoryData) -> plt.Figure:
    """Fig. 3.8 from the baseline point-mass case (baseline T/W, α_max and V_f): its metadata's
    ``start_speed_family``; an unsolved or absent case gives an empty figure with a note."""
    cases = [(row, frame) for row, frame in d.select("point_mass", "cg") if row["success"]]
    title = f"Fig. 3.8: point-mass climb with the optimal controls from varying V0 ({_baseline_text(d.baseline)})"
    if not cases:
        return fig_3_8([], title)
    name = cases[0][0]["name"]
    extra = d.case_extra(name)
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
    """The baseline (T/W_max, α_max, V_f) as title text."""
    return f"T/W_max = {b['thrust_to_weight']:g}, α_max = {b['alpha_max_deg']:g}°, V_f = {b['final_speed']:g}"


#: Renderer of each Chapter 3 figure (the figure number is in each title).
TRAJECTORY_RENDERERS: dict[str, Callable[[TrajectoryData], plt.Figure]] = {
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

if list(TRAJECTORY_RENDERERS) != TRAJECTORY_FIGURES:  # the names the workflow expands must match
    raise ImportError("perchpipe.report.figures.names.TRAJECTORY_FIGURES differs from TRAJECTORY_RENDERERS")
