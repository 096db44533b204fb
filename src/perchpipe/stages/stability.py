"""Stage ``stability``: the (2.17) plant and its modes at every trim point of the sweep and the schedules.

:func:`run` reads both trim artifacts (checking they were trimmed for this model's body c.g.),
builds :class:`StabilitySettings` from ``config["stability"]`` once, runs
:func:`perchpipe.flight.stability.analyse` and writes ``results/stability/eigenvalues.parquet``
and ``results/stability/plants.parquet``.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Mapping
from typing import Any

from perchpipe.aircraft import airframe as ac_mod
from perchpipe.aircraft.loads import AircraftModel
from perchpipe.flight.stability import STATE, TRIMMED, analyse, check_summary, summary, trim_frame
from perchpipe.stages.aero import read_database
from perchpipe.stages.calibration import calibrated_aircraft
from perchpipe.tools.io import configure_job_log, read_parquet, write_parquet

__all__ = ["StabilitySettings", "run"]

_log = logging.getLogger("perchpipe.flight.stability")


@dataclasses.dataclass(frozen=True)
class StabilitySettings:
    """The central-difference steps of the derivatives: α and δe in degrees, speed as a fraction of V."""

    fd_step_deg: float
    fd_speed_step: float

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> StabilitySettings:
        return cls(fd_step_deg=float(cfg["fd_step_deg"]), fd_speed_step=float(cfg["fd_speed_step"]))


def run(
    *,
    cfg: Mapping[str, Any],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    sweep: str,
    maneuvers: str,
    outputs: Mapping[str, str],
    log: str | None = None,
    calibration: str | None = None,
) -> None:
    """Rule ``stability``: writes ``outputs['eigenvalues']`` and ``outputs['plants']``.

    ``calibration``: the calibration stage's parameters artifact; the aircraft is then
    :func:`perchpipe.stages.calibration.calibrated_aircraft` of ``aircraft`` (issue 18)."""
    configure_job_log(log)
    aircraft = calibrated_aircraft(aircraft, calibration)
    model = AircraftModel.build(ac_mod.aircraft_from_mapping(aircraft), read_database(wingbody, tail))
    sw, sw_meta = read_parquet(sweep, expected="trim/sweep")
    mv, mv_meta = read_parquet(maneuvers, expected="trim/maneuvers")
    for name, meta in (("sweep", sw_meta), ("maneuvers", mv_meta)):
        cg = (meta.get("extra") or {}).get("body_cg_x_m")
        if cg is not None and abs(cg - model.body_cg_x_m) > 1e-9:
            raise ValueError(
                f"{name}: trimmed with body c.g. {cg} m, but this model places it at {model.body_cg_x_m} m "
                "(aircraft or database differ from the trim stage's)"
            )
    settings = StabilitySettings.from_config(cfg)
    trim = trim_frame(sw, mv)
    plants, eig = analyse(model, trim, step_deg=settings.fd_step_deg, speed_step=settings.fd_speed_step)
    info = summary(eig) | {"plant_vs_eom": check_summary(plants)}
    _log.info(
        "stability at %d trim points (%d trimmed): %s", len(plants), int((plants["status"] == TRIMMED).sum()), info
    )
    slice_ = {"stability": cfg, "aircraft": aircraft}
    extra = {"body_cg_x_m": model.body_cg_x_m, "state": list(STATE), "input": "elevator_rad", "summary": info}
    write_parquet(eig, outputs["eigenvalues"], artifact="stability/eigenvalues", config_slice=slice_, extra=extra)
    write_parquet(plants, outputs["plants"], artifact="stability/plants", config_slice=slice_, extra=extra)
