"""Stage ``stall_figures``: Figs 3.5–3.7 of the separated-flow model, and the curves they draw.

:func:`run` builds the study's stall model from ``trajectories.stall``
(:meth:`perchpipe.stages.trajectory.settings.StallSettings.from_config`, the one parser of that
slice) and the aircraft's loads model from the aero database and the aircraft mapping, computes the
curves with :mod:`perchpipe.flight.stall_curves`, draws them with
:mod:`perchpipe.report.figures.ch3_stall` and writes the three PNGs and
``results/stall/curves.parquet`` (every plotted curve, long form, one ``figure`` column).
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero import stall
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.aircraft.loads import AircraftModel
from perchpipe.flight import stall_curves
from perchpipe.report.figures.ch3_stall import hysteresis_figure, mixing_figure, static_stall_figure
from perchpipe.report.figures.names import STALL_FIGURES
from perchpipe.report.figures.style import save_figure
from perchpipe.stages.aero import read_database
from perchpipe.stages.calibration import calibrated_aircraft
from perchpipe.stages.trajectory.settings import StallSettings
from perchpipe.tools.io import configure_job_log, write_parquet

__all__ = ["CURVES", "FigureSettings", "compute_curves", "run"]

_log = logging.getLogger(__name__)

#: Output key of the curves artifact (the figures' keys are :data:`STALL_FIGURES`).
CURVES = "curves"
#: Units and meaning of the curves artifact's columns (stored in its metadata).
COLUMNS = {
    "figure": "fig_3_5 (p0), fig_3_6 (static curves) or fig_3_7 (last cycle of a pitch oscillation)",
    "alpha_deg": "angle of attack of the fuselage, deg",
    "p0_form": "fig_3_5: form of (3.14) (perchpipe.aero.stall.steady_mixing)",
    "p0": "fig_3_5: steady mixing state, -",
    "state": "fig_3_6: steady (each surface at p0 of its own angle), attached (p = 1) or separated (p = 0)",
    "elevator_deg": "fig_3_6 and fig_3_7: elevator deflection, deg",
    "CL": "lift coefficient of the aircraft on S, -",
    "CD": "fig_3_6: drag coefficient of the aircraft on S, -",
    "CM": "pitching-moment coefficient about the c.g. on S and the mean aerodynamic chord, nose up, -",
    "alpha_tail_deg": "the tail's angle of attack, deg",
    "p_body": "mixing state of the centre body, -",
    "p_wing": "mixing state of the outboard wings, -",
    "p_tail": "mixing state of the tail, -",
    "reduced_frequency": "fig_3_7: k = omega cbar / (2 V), -",
    "phase_rad": "fig_3_7: phase omega t within the last cycle, rad (alpha = alpha_m + dalpha sin phase)",
    "alpha_dot_radps": f"fig_3_7: dalpha/dt = pitch rate q at V = {stall_curves.SPEED_MPS:g} m/s, rad/s",
    "stroke": "fig_3_7: up (alpha rising) or down",
}


@dataclasses.dataclass(frozen=True)
class FigureSettings:
    """What the figures show (fixed here; the physics comes from the config and the aircraft).

    p0 over 0–90°; the static curves over −10° to 90° at the elevator's two limits and its nominal
    value; the loop: α = 15° ± 10° (through the 16° centre of (3.14)) at three reduced frequencies
    about the classic dynamic-stall range (k = 0.02 nearly quasi-steady, 0.1 strongly lagged).
    """

    p0_alpha_deg: tuple[float, float, float] = (0.0, 90.0, 0.1)
    static_alpha_deg: tuple[float, float, float] = (-10.0, 90.0, 0.25)
    alpha_mean_deg: float = 15.0
    amplitude_deg: float = 10.0
    reduced_frequencies: tuple[float, ...] = (0.02, 0.05, 0.1)
    n_cycles: int = 5


def _grid(spec: tuple[float, float, float]) -> np.ndarray:
    start, stop, step = spec
    return start + step * np.arange(int(round((stop - start) / step)) + 1)


def compute_curves(
    model: AircraftModel, stall_model: stall.StallModel, settings: FigureSettings = FigureSettings()
) -> tuple[dict[str, pd.DataFrame], dict[str, Any]]:
    """The frames of the three figures ({"p0", "static", "loops"}) and a summary of them (the loops'
    areas and closures, the elevators drawn), for ``model`` with ``stall_model``."""
    nom = model.aircraft.nominal
    lo, hi = model.aircraft.limits["elevator_deg"]
    elevators = sorted({float(lo), float(nom["elevator_deg"]), float(hi)})
    p0 = stall_curves.mixing_curves(_grid(settings.p0_alpha_deg), stall_model)
    static = stall_curves.static_curves(model, stall_model, _grid(settings.static_alpha_deg), elevators)
    c = stall_curves.nominal_controls(model)
    loops, areas, closures = [], {}, {}
    for k in settings.reduced_frequencies:
        r = stall_curves.hysteresis_loop(
            model,
            stall_model,
            c,
            alpha_mean_deg=settings.alpha_mean_deg,
            amplitude_deg=settings.amplitude_deg,
            reduced_frequency=k,
            n_cycles=settings.n_cycles,
        )
        loops.append(r.frame.assign(elevator_deg=float(nom["elevator_deg"])))
        areas[float(k)], closures[float(k)] = r.area_rad, r.closure
    summary = {
        "elevator_deg": elevators,
        "loop_area_rad": {f"{k:g}": v for k, v in areas.items()},
        "loop_closure": {f"{k:g}": v for k, v in closures.items()},
        "motion_deg": [settings.alpha_mean_deg, settings.amplitude_deg],
        "database_alpha_deg": list(model.bounds["alpha"]),
        "body_cg_x_m": model.body_cg_x_m,
        "stall_model": dataclasses.asdict(stall_model),
        "speed_mps": stall_curves.SPEED_MPS,
    }
    return {"p0": p0, "static": static, "loops": pd.concat(loops, ignore_index=True)}, summary


def run(
    *,
    cfg: Mapping[str, Any],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    outputs: Mapping[str, str],
    log: str | None = None,
    calibration: str | None = None,
    figures: FigureSettings = FigureSettings(),
) -> None:
    """Rule ``stall_figures``: ``cfg`` the ``trajectories`` slice holding ``stall``, ``aircraft`` the
    aircraft mapping; writes ``outputs[name]`` for each of :data:`STALL_FIGURES` and ``outputs["curves"]``
    (``figures``: what they show, the rule's defaults unless a test asks for less).

    ``calibration``: the calibration stage's parameters artifact; the aircraft is then
    :func:`perchpipe.stages.calibration.calibrated_aircraft` of ``aircraft`` (issue 18)."""
    configure_job_log(log)
    aircraft = calibrated_aircraft(aircraft, calibration)
    missing = [k for k in (*STALL_FIGURES, CURVES) if k not in outputs]
    if missing:
        raise ValueError(f"stall_figures: outputs lack {missing}")
    stall_model = StallSettings.from_config(cfg["stall"]).model()
    model = AircraftModel.build(ac_mod.aircraft_from_mapping(aircraft), read_database(wingbody, tail))
    frames, summary = compute_curves(model, stall_model, figures)
    _log.info("stall figures: loop areas %s, closures %s", summary["loop_area_rad"], summary["loop_closure"])
    fig_5, fig_6, fig_7 = STALL_FIGURES
    marks = (stall_model.alpha_attached_deg, stall_model.alpha_center_deg, stall_model.alpha_separated_deg)
    save_figure(mixing_figure(frames["p0"], stall_model.p0_form, marks), outputs[fig_5])
    save_figure(static_stall_figure(frames["static"], tuple(model.bounds["alpha"])), outputs[fig_6])
    nominal = frames["static"][
        (frames["static"]["state"] == "steady")
        & (frames["static"]["elevator_deg"] == float(model.aircraft.nominal["elevator_deg"]))
    ]
    areas = {float(k): v for k, v in summary["loop_area_rad"].items()}
    save_figure(hysteresis_figure(frames["loops"], nominal, areas, tuple(summary["motion_deg"])), outputs[fig_7])
    curves = pd.concat(
        [frames["p0"].assign(figure="fig_3_5"), frames["static"].assign(figure="fig_3_6")]
        + [frames["loops"].assign(figure="fig_3_7")],
        ignore_index=True,
    )
    curves = curves[[c for c in COLUMNS if c in curves]]
    write_parquet(
        curves,
        outputs[CURVES],
        artifact="stall/curves",
        config_slice={"trajectories": dict(cfg), "aircraft": aircraft},
        extra={"columns": COLUMNS, "summary": summary},
    )
