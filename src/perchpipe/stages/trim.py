"""Stage ``trim_sweep``: trim of the ARES-C over the sweep of Fig. 2.9 and along the schedules of Figs 2.11–2.12.

:func:`settings` turns ``config["trim"]`` into :class:`TrimSettings` once; :func:`run` builds the
aircraft model from the aircraft and the aero database, trims (:mod:`perchpipe.flight.trim`) and
writes ``results/trim/sweep.parquet`` and ``results/trim/maneuvers.parquet``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from perchpipe.aero.tables import grid_values
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.aircraft.loads import AircraftModel
from perchpipe.flight.trim import SCHEDULE_KEYS, ManeuverSchedule, maneuvers, optimum_alphas, sweep
from perchpipe.stages.aero import read_database
from perchpipe.stages.calibration import calibrated_aircraft
from perchpipe.tools.io import configure_job_log, write_parquet

__all__ = ["TrimSettings", "run", "schedules", "settings"]


@dataclasses.dataclass(frozen=True)
class TrimSettings:
    """``config["trim"]``: the sweep's grids (degrees), the morphing schedules and the points per schedule."""

    sweep_alpha_deg: tuple[float, ...]
    sweep_flaperon_deg: tuple[float, ...]
    maneuvers: tuple[ManeuverSchedule, ...]
    maneuver_steps: int


def schedules(cfg: Mapping[str, Mapping[str, Any]]) -> tuple[ManeuverSchedule, ...]:
    """The schedules of ``trim.maneuvers`` (name -> {parameter: [start, end]}), in the mapping's order."""
    out = []
    for name, sched in cfg.items():
        pairs = {key: tuple(float(v) for v in sched[key]) for key in SCHEDULE_KEYS if key in sched}
        out.append(ManeuverSchedule(name=str(name), **pairs))
    return tuple(out)


def settings(cfg: Mapping[str, Any]) -> TrimSettings:
    """The typed settings of the ``trim`` config slice (validated, defaults filled in)."""
    return TrimSettings(
        sweep_alpha_deg=tuple(float(a) for a in grid_values(cfg["sweep"]["alpha_deg"])),
        sweep_flaperon_deg=tuple(float(f) for f in cfg["sweep"]["flaperon_deg"]),
        maneuvers=schedules(cfg["maneuvers"]),
        maneuver_steps=int(cfg["maneuver_steps"]),
    )


def run(
    *,
    cfg: Mapping[str, Any],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    outputs: Mapping[str, str],
    log: str | None = None,
    calibration: str | None = None,
) -> None:
    """Rule ``trim_sweep``: writes ``outputs['sweep']`` and ``outputs['maneuvers']``.

    ``calibration``: the calibration stage's parameters artifact; the aircraft is then
    :func:`perchpipe.stages.calibration.calibrated_aircraft` of ``aircraft`` (issue 18)."""
    configure_job_log(log)
    aircraft = calibrated_aircraft(aircraft, calibration)
    trim = settings(cfg)
    model = AircraftModel.build(ac_mod.aircraft_from_mapping(aircraft), read_database(wingbody, tail))
    sw = sweep(model, trim.sweep_alpha_deg, trim.sweep_flaperon_deg)
    mv = maneuvers(model, trim.maneuvers, trim.maneuver_steps)
    extra = {
        "optimum": optimum_alphas(sw),
        "body_cg_x_m": model.body_cg_x_m,
        "statuses": {k: int(v) for k, v in sw["status"].value_counts().items()},
    }
    slice_ = {"trim": cfg, "aircraft": aircraft}
    write_parquet(sw, outputs["sweep"], artifact="trim/sweep", config_slice=slice_, extra=extra)
    write_parquet(
        mv,
        outputs["maneuvers"],
        artifact="trim/maneuvers",
        config_slice=slice_,
        extra={"body_cg_x_m": model.body_cg_x_m},
    )
