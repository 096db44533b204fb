"""Stage ``simulate``: one maneuver of ``trim.maneuvers`` flown open loop (Figs 2.14–2.16).

:func:`run` builds :class:`SimulationSettings` from ``config["simulation"]`` once, reads the
maneuver's trim sequence from ``results/trim/maneuvers.parquet``, commands it
(:func:`perchpipe.flight.command.schedule_from_trim`), integrates
(:func:`perchpipe.flight.simulate.simulate`) and writes ``results/simulation/{case}.parquet``.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Mapping
from typing import Any

import numpy as np

from perchpipe.aircraft import airframe as ac_mod
from perchpipe.aircraft.loads import AircraftModel
from perchpipe.flight.command import schedule_from_trim, trim_initial_state
from perchpipe.flight.simulate import INVALID, SimulationResult, empty_result, simulate
from perchpipe.stages.aero import read_database
from perchpipe.stages.calibration import calibrated_aircraft
from perchpipe.tools.io import configure_job_log, read_parquet, write_parquet

__all__ = ["SimulationSettings", "run"]

_log = logging.getLogger("perchpipe.flight.simulate")


@dataclasses.dataclass(frozen=True)
class SimulationSettings:
    """``config["simulation"]``: the command window and run length (s), the integrator and the output grid."""

    t_start_s: float
    t_end_s: float
    t_final_s: float
    method: str
    rtol: float
    atol: float
    output_step_s: float
    interpolation: str

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> SimulationSettings:
        return cls(
            t_start_s=float(cfg["t_start_s"]),
            t_end_s=float(cfg["t_end_s"]),
            t_final_s=float(cfg["t_final_s"]),
            method=str(cfg["method"]),
            rtol=float(cfg["rtol"]),
            atol=float(cfg["atol"]),
            output_step_s=float(cfg["output_step_s"]),
            interpolation=str(cfg["interpolation"]),
        )


def run(
    *,
    cfg: Mapping[str, Any],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    maneuvers: str,
    output: str,
    log: str | None = None,
    case: str,
    calibration: str | None = None,
) -> SimulationResult:
    """Rule ``simulate``: simulate maneuver ``case`` and write ``output``.

    ``calibration``: the calibration stage's parameters artifact; the aircraft is then
    :func:`perchpipe.stages.calibration.calibrated_aircraft` of ``aircraft`` (issue 18).

    A trim sequence that cannot be commanded (untrimmed points) is written as an empty history
    with status ``invalid_command`` and the reason, so the figures and the metadata say so.
    """
    configure_job_log(log)
    aircraft = calibrated_aircraft(aircraft, calibration)
    frame, meta = read_parquet(maneuvers, expected="trim/maneuvers")
    settings = SimulationSettings.from_config(cfg)
    if case not in set(frame["maneuver"]):
        raise ValueError(f"{maneuvers}: no maneuver {case!r} (has {sorted(set(frame['maneuver']))})")
    sequence = frame[frame["maneuver"] == case]
    body_cg = meta.get("extra", {}).get("body_cg_x_m")
    # The trim sequence is a trim for the c.g. it was computed with: use that one.
    model = AircraftModel.build(
        ac_mod.aircraft_from_mapping(aircraft), read_database(wingbody, tail), body_cg_x_m=body_cg
    )
    try:
        sched = schedule_from_trim(sequence, settings.t_start_s, settings.t_end_s, interpolation=settings.interpolation)
    except ValueError as exc:
        x0 = np.full(6, np.nan)
        result = empty_result(INVALID, str(exc), settings.method, settings.t_final_s)
        _log.error("case %s not simulated: %s", case, exc)
    else:
        x0 = trim_initial_state(sequence)
        result = simulate(
            model,
            sched,
            x0,
            settings.t_final_s,
            method=settings.method,
            rtol=settings.rtol,
            atol=settings.atol,
            output_step_s=settings.output_step_s,
        )
    summary = result.summary()
    _log.info("case %s: %s", case, summary)
    extra = {
        **{k: v for k, v in summary.items() if k not in ("wall_time_s", "integration_time_s")},
        "case": case,
        "body_cg_x_m": model.body_cg_x_m,
        "initial_state": [float(v) for v in x0] if np.all(np.isfinite(x0)) else None,
    }
    write_parquet(
        result.frame(),
        output,
        artifact="simulation",
        config_slice={"simulation": cfg, "aircraft": aircraft, "case": case},
        extra=extra,
    )
    return result
