"""One evaluation of the calibration targets for a vector of fitted parameters, made cheap.

:class:`Evaluator` builds the loads model (and so the database's interpolants) once; each
:meth:`Evaluator.evaluate` swaps in the aircraft with the parameters applied, places the body
c.g. for its static margin (:func:`perchpipe.aircraft.loads.place_body_cg`) and computes only
what the targets read: the trim sweep (the study's α grid at its flaperons and the Fig. 2.10
flaperon), the schedules the targets name, the (2.17) modes at the Fig. 2.10 sweep and the
schedules' ends (no EOM cross-check), and the maneuver simulations, at a tolerance of the
caller's choice (looser during the fit; the fit verifies its end point at the study's).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero.database import AeroDatabase
from perchpipe.aircraft.airframe import aircraft_from_mapping
from perchpipe.aircraft.loads import AircraftModel, Controls, loads, place_body_cg
from perchpipe.calibration.keys import apply
from perchpipe.calibration.targets import METRICS, Frames, MetricValue, Target
from perchpipe.flight.command import schedule_from_trim, trim_initial_state
from perchpipe.flight.simulate import simulate
from perchpipe.flight.stability import analyse, trim_frame
from perchpipe.flight.trim import maneuvers, sweep

__all__ = ["Evaluation", "Evaluator"]


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """The parameters, every target's :class:`MetricValue` (by id), the frames and the wall time (s)."""

    values: Mapping[str, float]
    metrics: Mapping[str, MetricValue]
    frames: Frames
    seconds: float


class Evaluator:
    """Evaluates the targets for parameter values; see the module doc.

    ``trim``, ``stability`` and ``simulation`` are the stages' settings objects
    (:class:`perchpipe.stages.trim.TrimSettings`, :class:`perchpipe.stages.stability.StabilitySettings`,
    :class:`perchpipe.stages.simulate.SimulationSettings`), so the calibration trims, linearises and
    flies exactly as the stages do.
    """

    def __init__(
        self,
        aircraft: Mapping[str, Any],
        database: AeroDatabase,
        targets: Sequence[Target],
        *,
        trim: Any,
        stability: Any,
        simulation: Any,
    ) -> None:
        self.aircraft = dict(aircraft)
        self.targets = tuple(targets)
        self.trim, self.stability, self.simulation = trim, stability, simulation
        self.base = AircraftModel.build(aircraft_from_mapping(self.aircraft), database)
        self.database = database
        conditions = [t.where for t in self.targets if t.where]
        fig_flaps = {float(w[2]) for w in conditions if w[:2] == ("flaperon_deg", "=") and w[2] != "nominal"}
        nominal = float(self.base.aircraft.nominal["flaperon_deg"])
        self.sweep_flaperon_deg = tuple(sorted({*trim.sweep_flaperon_deg, *fig_flaps, nominal}))
        self.figure_flaperon_deg = tuple(sorted(fig_flaps))
        wanted = {t.maneuver for t in self.targets if t.maneuver}
        self.schedules = tuple(s for s in trim.maneuvers if s.name in wanted)
        self.simulated = {t.maneuver for t in self.targets if t.maneuver and t.metric in ("peak_alpha", "final_alpha")}
        self.evaluations = 0

    def model(self, values: Mapping[str, float]) -> AircraftModel:
        """The loads model of the aircraft with ``values`` applied, reusing the base model's interpolants."""
        ac = aircraft_from_mapping(apply(self.aircraft, values))
        m = dataclasses.replace(self.base, aircraft=ac)
        return dataclasses.replace(m, body_cg_x_m=place_body_cg(m))

    def check_model(self, values: Mapping[str, float]) -> float:
        """Largest relative difference of :meth:`model`'s loads (and body c.g.) from a fresh
        :meth:`AircraftModel.build` at a few states: 0 unless the build derives something from
        the fitted keys that :meth:`model` does not redo (then the shortcut is wrong)."""
        ours = self.model(values)
        fresh = AircraftModel.build(aircraft_from_mapping(apply(self.aircraft, values)), self.database)
        c = Controls(elevator_rad=0.02, flaperon_rad=0.05)
        alpha = np.radians([-2.0, 3.0, 8.0])
        a, b = (loads(m, 12.0, alpha, 0.3, 0.1, c) for m in (ours, fresh))
        diffs = [abs(ours.body_cg_x_m - fresh.body_cg_x_m)]
        for name in ("lift_N", "drag_N", "moment_cg_Nm"):
            x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
            diffs.append(float(np.max(np.abs(x - y)) / max(float(np.max(np.abs(y))), 1e-12)))
        return max(diffs)

    def evaluate(
        self, values: Mapping[str, float], *, rtol: float | None = None, output_step_s: float | None = None
    ) -> Evaluation:
        """Every target's metric for ``values``; the simulations at ``rtol`` (= atol) and on an
        output grid of ``output_step_s`` if given, else at the study's tolerances and grid."""
        t0 = time.perf_counter()
        model = self.model(values)
        sw = sweep(model, self.trim.sweep_alpha_deg, self.sweep_flaperon_deg)
        if self.schedules:
            mv = maneuvers(model, self.schedules, self.trim.maneuver_steps)
        else:
            mv = pd.DataFrame(columns=["maneuver", "s", *sw.columns])
        rows_sw = sw[sw["flaperon_deg"].round(9).isin([round(f, 9) for f in self.figure_flaperon_deg])]
        ends = mv[np.isclose(mv["s"].astype(float), 0.0) | np.isclose(mv["s"].astype(float), 1.0)]
        plants, eig = analyse(
            model,
            trim_frame(rows_sw, ends),
            step_deg=self.stability.fd_step_deg,
            speed_step=self.stability.fd_speed_step,
            check_eom=False,
        )
        present = set(mv["maneuver"])
        sims = {
            name: self._simulate(model, mv[mv["maneuver"] == name], rtol, output_step_s)
            for name in self.simulated & present
        }
        frames = Frames(sw, plants, eig, sims, float(model.aircraft.nominal["flaperon_deg"]))
        metrics = {t.id: METRICS[t.metric](frames, t) for t in self.targets}
        self.evaluations += 1
        return Evaluation(dict(values), metrics, frames, time.perf_counter() - t0)

    def _simulate(
        self, model: AircraftModel, sequence: pd.DataFrame, rtol: float | None, output_step_s: float | None
    ) -> dict[str, Any]:
        """The summary of one maneuver's simulation, as the simulate stage flies it."""
        s = self.simulation
        try:
            sched = schedule_from_trim(sequence, s.t_start_s, s.t_end_s, interpolation=s.interpolation)
        except ValueError as exc:
            return {"status": "invalid_command", "success": False, "message": str(exc)}
        tol_r, tol_a = (s.rtol, s.atol) if rtol is None else (rtol, rtol)
        result = simulate(
            model,
            sched,
            trim_initial_state(sequence),
            s.t_final_s,
            method=s.method,
            rtol=tol_r,
            atol=tol_a,
            output_step_s=s.output_step_s if output_step_s is None else output_step_s,
        )
        out = result.summary()
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in out.items()}
