"""Chapter 2 figures of flight: trim (Figs 2.9, 2.11, 2.12), stability (Figs 2.10, 2.13), maneuvers (Figs 2.14-2.16).

Each function takes the trim, stability or simulation frames and returns a figure;
:data:`TRIM_FIGURES` and :data:`SIMULATION_FIGURES` map figure names to renderers over
``{input: (frame, metadata)}``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.report.figures.style import plt

# --- Chapter 2: linear stability (Figs 2.10, 2.13) ---------------------------------------

_MODE_MARKERS = {"short_period": "o", "phugoid": "s", "real_fast": "^", "real_slow": "v"}


def _mode_marker(mode: str) -> str:
    """Marker of a mode (o short period, s phugoid, ^ v real roots; D otherwise)."""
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
    """Axis limits framing ``roots`` (with the imaginary axis) for the zoomed panel."""
    if roots.empty:
        return
    re, im = roots["real_per_s"], roots["imag_radps"]
    span_re = max(float(re.max() - re.min()), 0.05)
    span_im = max(float(im.abs().max()), 0.05)
    ax.set_xlim(float(re.min()) - 0.15 * span_re, max(float(re.max()), 0.0) + 0.15 * span_re)
    ax.set_ylim(-1.15 * span_im, 1.15 * span_im)


def eigenvalues_alpha_figure(eig: pd.DataFrame, flaperon_deg: float) -> plt.Figure:
    """Fig 2.10: eigenvalues of the eq. (2.17) plant over the trim sweep in α at one flaperon setting."""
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


# --- trim and maneuver simulation (Chapter 2, Figs 2.9, 2.11, 2.12, 2.14-2.16) -------------

_MANEUVER_LABEL = {"perch_initiation": "perch initiation", "pitch_up": "pitch-up"}


def _maneuver_label(name: str) -> str:
    """Legend text of a maneuver name."""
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
    """Shade the command window of the simulation config in ``meta``."""
    cfg = meta.get("config", {}).get("simulation", {})
    if "t_start_s" in cfg and "t_end_s" in cfg:
        ax.axvspan(cfg["t_start_s"], cfg["t_end_s"], color="0.9", zorder=0)


def _outside(ax: plt.Axes, df: pd.DataFrame, xcol: str, ycol: str) -> None:
    """Mark in red the points outside the aero database."""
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
    """Legend label of Fig. 2.16: the run's label with its peak and final α."""
    label = _run_label(name, meta)
    extra = meta.get("extra", {})
    if extra.get("peak_alpha_deg") is not None:
        label += (
            f" (peak α {extra['peak_alpha_deg']:.2f}° at {extra['t_peak_alpha_s']:.1f} s,"
            f" final {extra['final_alpha_deg']:.2f}°)"
        )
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
