"""The aircraft perch for the global search (:mod:`perchpipe.ocp.search`): designed starts of the
joint dive + climb NLP (:class:`perchpipe.ocp.perch.JointNLP`), its basin hops and its active bounds.

A start is a pull-up and a dive of designed shape (:func:`designed_guess`): the speed at the
lowest point, the climb's duration and peak flight-path angle, the dive's duration and start
speed, and a level for each actuator the configuration moves (held in the climb, reached
linearly in the dive). IPOPT needs only the topology; the design spreads the starts over it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import cumulative_trapezoid

from perchpipe.aircraft.loads import AircraftModel
from perchpipe.ocp import search
from perchpipe.ocp.aircraft import AircraftProblem, AircraftTrajectory, CruiseState, PerchResult, rate_name
from perchpipe.ocp.aircraft_phases import FLIGHT, GAMMA, THETA, H, Q, V, X, climb_guess, dive_guess, guess_from
from perchpipe.ocp.perch import JointNLP
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings

FloatArray = NDArray[np.float64]

#: the design coordinates shared by both configurations (then one level per actuator)
FLIGHT_DIMENSIONS = ("start_speed", "climb_time", "climb_gamma_peak", "dive_time", "dive_start_speed")
CLIMB_TIME_RANGE = (1.0, 5.0)  # √(l/g), log-uniform
DIVE_TIME_RANGE = (1.0, 10.0)  # √(l/g), log-uniform (clipped to the dive's bound)
GAMMA_PEAK_RANGE = (0.8, 1.6)  # rad
#: largest excursion of a designed actuator level from its cruise value (rad)
ACTUATOR_SPAN_RAD = float(np.radians(20.0))
#: the climb's longest duration in :class:`perchpipe.ocp.aircraft_phases.Segment` and the speed ceiling
CLIMB_TIME_MAX, SPEED_CEILING = 40.0, 5.0
#: the NLP's bounds that are neither physics nor the dissertation's
#: (``mesh_resolution``: the mesh refinement left an interval above its defect tolerance)
ARTIFICIAL_BOUNDS = ("V0_min", "V0_max", "dive_time_max", "t_final_max", "speed_ceiling", "mesh_resolution")


def _log_range(u: float, lo_hi: tuple[float, float]) -> float:
    lo, hi = lo_hi
    return float(lo * (hi / lo) ** u)


def _phase(problem: AircraftProblem, name: str, g: tuple) -> AircraftTrajectory:
    tau, states, controls, tf = g
    return AircraftTrajectory(
        name, problem.configuration, True, "guess", float("nan"), float(tf), tau * tf, states, controls,
        problem.actuators, 0, 0.0, float("nan"),
    )  # fmt: skip


def designed_guess(problem: AircraftProblem, cruise: CruiseState, u: FloatArray) -> PerchResult:
    """The joint NLP's guess of design point ``u`` (:data:`FLIGHT_DIMENSIONS`, then the actuators)."""
    lo, hi = problem.V0_bounds
    lo = max(lo, problem.Vf + 0.3)
    V0 = lo + (min(hi, 3.5) - lo) * float(u[0])
    tau, states, controls, _ = climb_guess(problem, cruise)
    tf_climb = _log_range(float(u[1]), CLIMB_TIME_RANGE)
    gamma = _log_range(float(u[2]), GAMMA_PEAK_RANGE) * np.sin(0.5 * np.pi * tau)
    states[:, V] = V0 + (problem.Vf - V0) * tau
    states[:, GAMMA], states[:, THETA] = gamma, gamma + 0.1
    # kinematically consistent: q = θ̇, (x, h) integrated from V and γ, from the lowest point (0, 0)
    t = tau * tf_climb
    states[:, Q] = np.gradient(states[:, THETA], t)
    states[:, X] = cumulative_trapezoid(states[:, V] * np.cos(gamma), t, initial=0.0)
    states[:, H] = cumulative_trapezoid(states[:, V] * np.sin(gamma), t, initial=0.0)
    S = problem.states
    levels = {}
    for k, name in enumerate(problem.actuators):
        c = getattr(cruise.controls, name)
        levels[name] = float(np.clip(c + (float(u[5 + k]) - 0.5) * 2 * ACTUATOR_SPAN_RAD, *problem.ranges[name]))
        states[:, S[name]] = levels[name]
    climb = (tau, states, controls, tf_climb)
    start_speed = cruise.V * (0.8 + 0.7 * float(u[4]))
    start = replace(cruise, V=start_speed, state=np.concatenate([[start_speed], cruise.state[1:]]))
    d_tau, d_states, d_controls, _ = dive_guess(problem, start, states[0])
    tf_dive = min(_log_range(float(u[3]), DIVE_TIME_RANGE), 0.9 * problem.dive_max_time)
    # the dive ends where the climb starts: positions shifted to the lowest point, the junction node shared
    d_states[:, [X, H]] -= d_states[-1, [X, H]] - states[0, [X, H]]
    d_states[-1, : len(FLIGHT)] = states[0, : len(FLIGHT)]
    for name in problem.actuators:  # dive_guess already interpolates the angles; rates for its duration
        d_controls[:, problem.controls[rate_name(name)]] = np.clip(
            np.gradient(d_states[:, S[name]], d_tau * tf_dive), -problem.rates[name], problem.rates[name]
        )
    return PerchResult(
        _phase(problem, "dive", (d_tau, d_states, d_controls, tf_dive)), _phase(problem, "climb", climb), cruise
    )


def active_bounds(problem: AircraftProblem, r: PerchResult, tol: float = 1e-4) -> tuple[str, ...]:
    """Names of the bounds active at perch ``r``: Table 3.1's and the dissertation's (α_max,
    actuator ranges ``<name>_range`` and rates ``<name>_rate``, T_max, the final pitch) and the NLP's
    own (:data:`ARTIFICIAL_BOUNDS`)."""
    out = []
    both = np.vstack([r.dive.states, r.climb.states])
    controls = np.vstack([r.dive.controls[1:], r.climb.controls])
    alpha = both[:, THETA] - both[:, GAMMA]
    if np.max(np.abs(alpha)) >= problem.alpha_max_rad * (1 - tol):
        out.append("alpha_max")
    S, C = problem.states, problem.controls
    for name in problem.actuators:
        lo, hi = problem.ranges[name]
        x = both[:, S[name]]
        if np.min(x) <= lo + tol * (hi - lo) or np.max(x) >= hi - tol * (hi - lo):
            out.append(f"{name}_range")
        if np.max(np.abs(controls[:, C[rate_name(name)]])) >= problem.rates[name] * (1 - tol):
            out.append(f"{name}_rate")
    if problem.thrust_max > 0 and np.max(controls[:, C["thrust_to_weight"]]) >= problem.thrust_max * (1 - tol):
        out.append("thrust_max")
    theta_f = r.climb.states[-1, THETA]
    if min(abs(theta_f - b) for b in problem.final_pitch_rad) < tol:
        out.append("final_pitch")
    V0 = r.climb.states[0, V]
    lo, hi = problem.V0_bounds
    if V0 <= lo * (1 + tol):
        out.append("V0_min")
    if V0 >= hi * (1 - tol):
        out.append("V0_max")
    if r.dive.t_final >= problem.dive_max_time * (1 - tol):
        out.append("dive_time_max")
    if r.climb.t_final >= CLIMB_TIME_MAX * (1 - tol):
        out.append("t_final_max")
    if np.max(both[:, V]) >= SPEED_CEILING * (1 - tol):
        out.append("speed_ceiling")
    return tuple(out)


def as_solve(problem: AircraftProblem, r: PerchResult) -> search.Solve:
    """A joint optimum as the search's :class:`~perchpipe.ocp.search.Solve` (objective: the weighted cost)."""
    penalty = sum(float(p.extra.get("smoothing_penalty", 0.0)) for p in (r.dive, r.climb))
    return search.Solve(
        success=bool(r.success),
        status=r.climb.status,
        undershoot=float(r.undershoot),
        dive_altitude=float(r.dive_altitude),
        objective=float(r.undershoot + problem.dive_weight * r.dive_altitude + penalty),
        start_speed=float(r.climb.states[0, V]),
        climb_time=float(r.climb.t_final),
        iterations=int(r.climb.iterations),
        wall_time_s=float(r.climb.wall_time_s),
        solution=r,
        active_bounds=active_bounds(problem, r),
    )


@dataclass(frozen=True, eq=False)
class Pilot:
    """The conventional aircraft a morphing start is first flown with: its problem, lookups, cruise
    and coarse NLP. From a designed guess IPOPT does not find the morphing NLP's feasible set within
    its cap (measured: 6 of 6 starts capped at 300 iterations); the conventional one it does, and
    its solution has the topology the morphing NLP needs (docs/decisions.md)."""

    problem: AircraftProblem
    nlp: JointNLP


def conventional_pilot(
    model: AircraftModel,
    problem: AircraftProblem,
    database: Any,
    cruise_alpha_rad: float,
    transcription: TranscriptionSettings,
    solver: SolverSettings,
) -> Pilot:
    """The :class:`Pilot` of a morphing ``problem``: the same aircraft, bounds and cost with the
    nominal configuration held and the elevator free."""
    from perchpipe.ocp.aircraft import cruise_trim, interpolants_for

    conv = replace(
        problem,
        configuration="conventional",
        fixed=replace(problem.fixed, elevator_rad=float(np.radians(model.aircraft.nominal["elevator_deg"]))),
    )
    cruise = cruise_trim(model, conv, cruise_alpha_rad)
    return Pilot(conv, JointNLP(model, conv, interpolants_for(database, conv), cruise, transcription, solver))


def piloted_guess(pilot: Pilot, problem: AircraftProblem, cruise: CruiseState, u: FloatArray) -> PerchResult:
    """A morphing guess: the conventional pilot's coarse solve from the design point's flight shape
    (its elevator level at the design's middle), mapped onto the morphing aircraft
    (:func:`perchpipe.ocp.aircraft_phases.guess_from`), then the morphing actuators offset from
    their mapped histories to the design's levels."""
    n_flight = len(FLIGHT_DIMENSIONS)
    conv_u = np.concatenate([np.asarray(u[:n_flight]), [0.5]])
    flown = pilot.nlp.solve(designed_guess(pilot.problem, pilot.nlp.cruise, conv_u))
    S = problem.states
    phases = []
    for k, ph in enumerate((flown.dive, flown.climb)):
        tau, states, controls, tf = guess_from(ph, problem, cruise)
        for j, name in enumerate(problem.actuators):
            offset = (float(u[n_flight + j]) - 0.5) * 2 * ACTUATOR_SPAN_RAD
            ramp = offset * tau if k == 0 else np.full_like(tau, offset)  # the dive starts in its trim
            states[:, S[name]] = np.clip(states[:, S[name]] + ramp, *problem.ranges[name])
            controls[:, problem.controls[rate_name(name)]] = np.clip(
                np.gradient(states[:, S[name]], tau * tf), -problem.rates[name], problem.rates[name]
            )
        phases.append(_phase(problem, ph.phase, (tau, states, controls, tf)))
    return PerchResult(phases[0], phases[1], cruise)


class AircraftSearch:
    """The aircraft perch as a :class:`perchpipe.ocp.search.Adapter`: the coarse and the fine joint
    NLPs built once each (when first needed), designed starts (for the morphing aircraft flown
    first by a conventional :class:`Pilot`) and hops."""

    def __init__(
        self,
        model: AircraftModel,
        problem: AircraftProblem,
        interpolants: dict[str, Any],
        cruise: CruiseState,
        transcriptions: dict[str, TranscriptionSettings],
        solvers: dict[str, SolverSettings],
        pilot: Pilot | None = None,
    ):
        self.model, self.problem, self.interpolants, self.cruise = model, problem, interpolants, cruise
        self.pilot = pilot
        self.transcriptions, self.solvers = transcriptions, solvers
        self.dimensions = FLIGHT_DIMENSIONS + tuple(f"{a.removesuffix('_rad')}_level" for a in problem.actuators)
        self._nlp: dict[str, JointNLP] = {}

    def nlp(self, stage: str) -> JointNLP:
        if stage not in self._nlp:
            self._nlp[stage] = JointNLP(
                self.model,
                self.problem,
                self.interpolants,
                self.cruise,
                self.transcriptions[stage],
                self.solvers[stage],
            )
        return self._nlp[stage]

    def guess(self, u: FloatArray) -> PerchResult:
        if self.pilot is not None:
            return piloted_guess(self.pilot, self.problem, self.cruise, u)
        return designed_guess(self.problem, self.cruise, u)

    def solve(self, guess: PerchResult, stage: str) -> search.Solve:
        return as_solve(self.problem, self.nlp(stage).solve(guess))

    def perturb(self, solve: search.Solve, rng: np.random.Generator, scale: float) -> PerchResult:
        """A hop: both phases' durations scaled by exp(``scale`` · N(0, 1)), each actuator's history
        offset by a smooth random ramp (``scale`` of :data:`ACTUATOR_SPAN_RAD`) within its range, the
        thrust offset by ``scale`` · T_max · N(0, 1); rates follow the new angles."""
        r: PerchResult = solve.solution
        p, S, C = self.problem, self.problem.states, self.problem.controls
        phases = []
        offsets = {n: scale * ACTUATOR_SPAN_RAD * rng.standard_normal(2) for n in p.actuators}
        dT = scale * p.thrust_max * rng.standard_normal()
        for k, ph in enumerate((r.dive, r.climb)):
            tf = float(ph.t_final * np.exp(scale * rng.standard_normal()))
            tau = ph.t / ph.t_final
            states, controls = ph.states.copy(), ph.controls.copy()
            for name in p.actuators:
                a, b = offsets[name]
                ramp = a + (b - a) * tau if k == 1 else a * tau  # the dive starts in its trim
                states[:, S[name]] = np.clip(states[:, S[name]] + ramp, *p.ranges[name])
                controls[:, C[rate_name(name)]] = np.clip(
                    np.gradient(states[:, S[name]], tau * tf), -p.rates[name], p.rates[name]
                )
            controls[:, C["thrust_to_weight"]] = np.clip(controls[:, C["thrust_to_weight"]] + dT, 0.0, p.thrust_max)
            phases.append(replace(ph, t=tau * tf, t_final=tf, states=states, controls=controls))
        return PerchResult(phases[0], phases[1], r.cruise)


#: the aircraft dive restarts: (start speed, dive duration √(l/g)); the start in level trim at the
#: cruise speed or at the optimum's V0, the guessed dive level (a level acceleration)
DIVE_RESTARTS = (("cruise", 10.0), ("V0", 3.0))


def restart_dive(
    adapter: AircraftSearch, best: search.Solve, first_index: int, parent: int, tolerance: float
) -> tuple[search.Solve, list[dict[str, Any]], list[float]]:
    """The best optimum's dive replaced by level ones (:data:`DIVE_RESTARTS`) and the joint NLP
    solved again from them with its climb kept, as the point mass's dive is restarted
    (:func:`perchpipe.ocp.point_mass_search.restart_dive`): every designed dive descends by the
    speed gain's energy, and where thrust exceeds drag a level acceleration may spend less. Rows
    ``source="dive_restart"``; a result better by more than ``tolerance`` replaces the best."""
    guesses = []
    r: PerchResult = best.solution
    p, S = adapter.problem, adapter.problem.states
    bottom = r.climb.states[0]
    for speed, tf in DIVE_RESTARTS:
        v = adapter.cruise.V if speed == "cruise" else float(bottom[V])
        start = replace(adapter.cruise, V=v, state=np.concatenate([[v], adapter.cruise.state[1:]]))
        tau, states, controls, _ = dive_guess(p, start, bottom, drop=0.0, tf=tf)
        states[:, [X, H]] += bottom[[X, H]] - states[-1, [X, H]]  # the dive ends where the climb starts
        states[-1, : len(FLIGHT)] = bottom[: len(FLIGHT)]
        for name in p.actuators:
            controls[:, p.controls[rate_name(name)]] = np.clip(
                np.gradient(states[:, S[name]], tau * tf), -p.rates[name], p.rates[name]
            )
        guesses.append(PerchResult(_phase(p, "dive", (tau, states, controls, tf)), r.climb, r.cruise))
    return search.restart(adapter, best, guesses, first_index, parent, tolerance, "dive_restart")


def encode(r: PerchResult) -> dict[str, Any]:
    """A perch as JSON-ready lists (no wall times: artifacts stay byte-identical)."""
    return {
        ph: {
            "success": bool(t.success),
            "status": t.status,
            "cost": float(t.cost),
            "t_final": float(t.t_final),
            "t": t.t.tolist(),
            "states": t.states.tolist(),
            "controls": t.controls.tolist(),
            "iterations": int(t.iterations),
            "constraint_violation": float(t.constraint_violation),
            "smoothing_penalty": float(t.extra.get("smoothing_penalty", 0.0)),
        }
        for ph, t in (("dive", r.dive), ("climb", r.climb))
    }


def decode(d: dict[str, Any], problem: AircraftProblem, cruise: CruiseState) -> PerchResult:
    """The perch of :func:`encode` (its cruise recomputed by the caller)."""
    phases = {
        ph: AircraftTrajectory(
            ph,
            problem.configuration,
            v["success"],
            v["status"],
            v["cost"],
            v["t_final"],
            np.array(v["t"]),
            np.array(v["states"]),
            np.array(v["controls"]),
            problem.actuators,
            v["iterations"],
            0.0,
            v["constraint_violation"],
            {"smoothing_penalty": v["smoothing_penalty"], "method": "joint"},
        )  # fmt: skip
        for ph, v in d.items()
    }
    return PerchResult(phases["dive"], phases["climb"], cruise, method="joint")
