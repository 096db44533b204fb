"""3-DOF maneuver simulation (Ch. 2 §3, §6; Figs 2.14–2.16): trim hold, energy bookkeeping, Ch. 2 trends, statuses.

Everything runs on the session's synthetic thin-airfoil database (``synthetic_database`` in
conftest.py, the approach of tests/test_aerotable.py), so no NeuralFoil is needed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from perchpipe.aircraft import loads as aircraft_loads
from perchpipe.flight import command, dynamics, simulate, trim
from perchpipe.stages import simulate as simulate_stage
from perchpipe.stages.trim import schedules as trim_schedules
from perchpipe.tools.io import read_parquet, write_parquet

SCHEDULES = {  # the default config's maneuvers (Ch. 2 §6)
    "perch_initiation": {
        "alpha_deg": [0.0, 5.0],
        "incidence_deg": [0.0, -5.0],
        "boom_deg": [-15.0, 45.0],
        "tail_incidence_deg": [-15.0, 45.0],
    },
    "pitch_up": {"alpha_deg": [0.0, 5.0], "boom_deg": [-15.0, -15.0], "tail_incidence_deg": [-15.0, -15.0]},
}
T_START, T_END, T_FINAL = 10.0, 30.0, 40.0


@pytest.fixture(scope="module")
def sequences(model):
    return trim.maneuvers(model, trim_schedules(SCHEDULES), 21)


@pytest.fixture(scope="module")
def runs(model, sequences):
    """Both maneuvers, commanded from 10 s to 30 s, 40 s in all (the pipeline's defaults)."""
    out = {}
    for name in SCHEDULES:
        seq = sequences[sequences.maneuver == name]
        sched = command.schedule_from_trim(seq, T_START, T_END)
        out[name] = (sched, simulate.simulate(model, sched, command.trim_initial_state(seq), T_FINAL))
    return out


def _trim_controls(row) -> aircraft_loads.Controls:
    return aircraft_loads.Controls(
        elevator_rad=math.radians(row.elevator_deg),
        flaperon_rad=math.radians(row.flaperon_deg),
        incidence_rad=math.radians(row.incidence_deg),
        boom_rad=math.radians(row.boom_deg),
        tail_incidence_rad=math.radians(row.tail_incidence_deg),
        thrust_N=row.thrust_N,
    )


# ---------------------------------------------------------------------------- the command


def test_schedule_plays_the_trim_sequence_in_time(sequences):
    seq = sequences[sequences.maneuver == "perch_initiation"].reset_index(drop=True)
    for interpolation in command.INTERPOLATIONS:
        sched = command.schedule_from_trim(seq, T_START, T_END, interpolation=interpolation)
        first, last = seq.iloc[0], seq.iloc[-1]
        for t, row in (
            (0.0, first),
            (T_START, first),
            (T_END, last),
            (T_FINAL, last),
            (T_START + 0.25 * 20, seq.iloc[5]),
        ):
            c = sched(t)
            assert math.degrees(c.elevator_rad) == pytest.approx(row.elevator_deg, abs=1e-12)
            assert math.degrees(c.boom_rad) == pytest.approx(row.boom_deg, abs=1e-12)
            assert c.thrust_N == pytest.approx(row.thrust_N, abs=1e-12)
        # the boom swings down, -15° -> 45°, linearly over the 20 s window: θ̇_b = 3 °/s inside, 0 outside
        assert math.degrees(sched(20.0).boom_rate_radps) == pytest.approx(3.0, rel=1e-9)
        assert sched(5.0).boom_rate_radps == 0.0 and sched(35.0).boom_rate_radps == 0.0
        assert sched(T_START, side=-1).boom_rate_radps == 0.0 and sched(T_START, side=1).boom_rate_radps != 0.0
    # halfway between two knots, linear interpolation is the mean of the neighbours
    lin = command.schedule_from_trim(seq, T_START, T_END)
    mid = lin(T_START + 20 * 0.5 * (seq.s[3] + seq.s[4]))
    assert math.degrees(mid.elevator_rad) == pytest.approx(0.5 * (seq.elevator_deg[3] + seq.elevator_deg[4]), abs=1e-12)
    bad = seq.copy()
    bad.loc[3, "status"] = trim.ELEVATOR_LIMIT
    with pytest.raises(ValueError, match="untrimmed points"):
        command.schedule_from_trim(bad, T_START, T_END)


# ---------------------------------------------------------------------------- physics checks


@pytest.mark.parametrize("alpha_deg, boom_deg", [(3.0, -15.0), (0.0, 45.0)])
def test_trimmed_state_stays_trimmed_for_60_s(model, alpha_deg, boom_deg):
    """No input, trim controls and thrust: after 60 s V, α, q, θ and γ have not moved."""
    row = trim.trim_points(
        model, math.radians(alpha_deg), 0.0, 0.0, math.radians(boom_deg), math.radians(boom_deg)
    ).iloc[0]
    assert row.status == trim.TRIMMED
    x0 = dynamics.body_state(row.V_mps, math.radians(alpha_deg), 0.0, math.radians(alpha_deg))
    r = simulate.simulate(model, command.constant_schedule(_trim_controls(row)), x0, 60.0, output_step_s=0.5)
    assert r.success and not r.left_database
    drift = {
        "V_mps": np.abs(r.V - row.V_mps).max(),
        "alpha_rad": np.abs(r.alpha - math.radians(alpha_deg)).max(),
        "q_radps": np.abs(r.q).max(),
        "theta_rad": np.abs(r.theta - math.radians(alpha_deg)).max(),
        "gamma_rad": np.abs(r.gamma).max(),
        "h_m": np.abs(r.h).max(),
    }
    print(f"trim drift over 60 s at α = {alpha_deg}°, θ_b = {boom_deg}°: {drift}")
    # measured: ≤ 1e-8 in V, α, q, θ, γ and ≤ 2e-7 m in h (the trim's own residual, integrated)
    assert drift["V_mps"] < 1e-6
    assert drift["alpha_rad"] < 1e-6 and drift["theta_rad"] < 1e-6 and drift["gamma_rad"] < 1e-6
    assert drift["q_radps"] < 1e-6
    assert drift["h_m"] < 1e-4


@pytest.mark.parametrize("name", list(SCHEDULES))
def test_energy_bookkeeping_along_the_maneuver(model, runs, name):
    """Independent of the integrator: Δ(½mV² + mgh) = ∫ (T u − D V) dt, with D from the model's loads.

    Lift is normal to the velocity and the morphing inertia term acts on q only, so thrust (along
    body x) and drag are the only forces that do work. The integral is a trapezoid rule on the
    0.05 s output grid; its error sets the tolerance (1e-5 of the thrust work, 1e-3 of the largest
    energy excursion).
    """
    sched, r = runs[name]
    assert r.success
    ac = model.aircraft
    m, g = ac.mass_kg, ac.gravity_mps2
    drag = np.empty(r.t_s.size)
    for k, (t, y) in enumerate(zip(r.t_s, r.state)):
        c = sched(t)
        dy = dynamics.body_rhs(model, y, c)
        V2 = y[0] ** 2 + y[1] ** 2
        drag[k] = float(
            aircraft_loads.loads(
                model, math.sqrt(V2), math.atan2(y[1], y[0]), y[2], (y[0] * dy[1] - y[1] * dy[0]) / V2, c
            ).drag_N
        )
    thrust = r.controls["thrust_N"]
    energy = 0.5 * m * r.V**2 + m * g * r.h
    work = cumulative_trapezoid(thrust * r.u - drag * r.V, r.t_s, initial=0.0)
    error = np.abs(energy - energy[0] - work)
    thrust_work = np.trapezoid(thrust * r.u, r.t_s)
    swing = np.abs(energy - energy[0]).max()
    print(
        f"{name}: ΔE = {energy[-1] - energy[0]:.4f} J, ∫P dt = {work[-1]:.4f} J, max |error| = {error.max():.2e} J "
        f"({error.max() / thrust_work:.1e} of the thrust work {thrust_work:.0f} J, {error.max() / swing:.1e} of the "
        f"largest excursion {swing:.1f} J)"
    )
    assert error.max() < 1e-5 * thrust_work
    assert error.max() < 1e-3 * swing
    np.testing.assert_allclose(r.drag_N, drag, rtol=1e-12, atol=1e-12)  # the recorded loads are the model's


def test_rk45_and_dop853_agree(model, sequences, runs):
    seq = sequences[sequences.maneuver == "perch_initiation"]
    sched, ref = runs["perch_initiation"]
    other = simulate.simulate(model, sched, command.trim_initial_state(seq), T_FINAL, method="DOP853")
    assert other.success
    # 2e-5: the trim point sits on a node of the linear tables (α = 0), a kink in the loads that the
    # two integrators step across differently (measured 1.2e-5 rad of α for 0.2 s before the command)
    np.testing.assert_allclose(other.state[:, :4], ref.state[:, :4], atol=2e-5)


def test_chapter_2_maneuver_trends(model, sequences, runs, record_property):
    """Ch. 2 §6: α settles near the commanded 5°; the pitch-up slows more. (Its "more ruddervator" is
    judged in the reproduction report on the real database; docs/decisions.md.)"""
    stats = {}
    for name, (_, r) in runs.items():
        assert r.success and not r.left_database, r.message
        s = r.summary()
        seq = sequences[sequences.maneuver == name]
        stats[name] = {
            "peak_alpha_deg": s["peak_alpha_deg"],
            "final_alpha_deg": s["final_alpha_deg"],
            "final_V_mps": s["final_V_mps"],
            "elevator_travel_deg": float(abs(seq.elevator_deg.iloc[-1] - seq.elevator_deg.iloc[0])),
            "trim_V_end_mps": float(seq.V_mps.iloc[-1]),
        }
        record_property(name, stats[name])
    print("maneuver statistics on the synthetic database:", stats)
    for name, st in stats.items():
        assert st["peak_alpha_deg"] > 5.0  # the command overshoots its quasi-static end point...
        assert abs(st["final_alpha_deg"] - 5.0) < 1.0, (name, st)  # ...and comes back near 5°
    p, u = stats["perch_initiation"], stats["pitch_up"]
    assert u["trim_V_end_mps"] < p["trim_V_end_mps"] and u["final_V_mps"] < p["final_V_mps"]


# ---------------------------------------------------------------------------- statuses


def test_leaving_the_database_is_reported(model):
    """A full nose-up ruddervator from cruise trim drives α past the table's 15°: flagged, with its time."""
    row = trim.trim_points(model, math.radians(3.0), 0.0, 0.0, math.radians(-15.0), math.radians(-15.0)).iloc[0]
    c = _trim_controls(row).with_(elevator_rad=math.radians(-20.0))
    x0 = dynamics.body_state(row.V_mps, math.radians(3.0), 0.0, math.radians(3.0))
    r = simulate.simulate(model, command.constant_schedule(c), x0, 5.0, rtol=1e-6, atol=1e-6)
    assert r.left_database
    assert r.t_left_database_s is not None and 0.0 < r.t_left_database_s < 5.0
    assert not r.in_database.all() and r.in_database[0]
    first_out = r.t_s[np.argmax(~r.in_database)]
    assert r.t_left_database_s <= first_out  # the event time is located before the first sample outside
    alpha_deg = np.degrees(r.alpha)
    assert (
        alpha_deg.max() > model.bounds["alpha"][1] or np.degrees(r.alpha_tail_rad).max() > model.bounds["alpha_tail"][1]
    )
    assert r.summary()["left_database"] is True and r.summary()["samples_outside_database"] > 0
    assert "in_database" in r.frame()


def test_failed_integrations_are_recorded_not_raised(model, sequences):
    seq = sequences[sequences.maneuver == "pitch_up"]
    sched = command.schedule_from_trim(seq, 1.0, 3.0)
    x0 = command.trim_initial_state(seq)
    # a tiny step with a small right-hand-side budget
    r = simulate.simulate(model, sched, x0, 4.0, max_step_s=1e-4, max_nfev=500)
    assert not r.success and r.status == simulate.BUDGET and "max_nfev = 500" in r.message
    assert 0.0 < r.t_reached_s < 4.0 and r.t_s.size >= 1 and r.t_s[-1] <= r.t_reached_s

    # a NaN from the command (e.g. an untrimmed thrust) after 1 s: the solver's failure is the status
    def poisoned(t, side=1):
        c = sched(t)
        return c.with_(thrust_N=math.nan) if t > 1.0 else c

    r = simulate.simulate(model, poisoned, x0, 4.0)
    assert not r.success and r.status == simulate.FAILED
    assert "non-finite" in r.message and r.t_reached_s == pytest.approx(1.0, abs=0.05)
    assert np.all(np.isfinite(r.state))

    # the model raising is an error status with the exception's text
    def broken(t, side=1):
        if t > 2.0:
            raise RuntimeError("actuator model failed")
        return sched(t)

    r = simulate.simulate(model, broken, x0, 4.0)
    assert r.status == simulate.ERROR and "actuator model failed" in r.message and not r.success


def test_run_writes_the_case_artifact(model, synthetic_database, sequences, tmp_path):
    database, _ = synthetic_database
    from test_aerotable import ARES

    paths = {k: str(tmp_path / f"{k}.parquet") for k in ("wingbody", "tail", "maneuvers")}
    write_parquet(database.wingbody, paths["wingbody"], artifact="aero/wingbody", config_slice={})
    write_parquet(database.tail, paths["tail"], artifact="aero/tail", config_slice={})
    write_parquet(
        sequences,
        paths["maneuvers"],
        artifact="trim/maneuvers",
        config_slice={},
        extra={"body_cg_x_m": model.body_cg_x_m},
    )
    cfg = {
        "t_start_s": 1.0,
        "t_end_s": 3.0,
        "t_final_s": 4.0,
        "method": "RK45",
        "rtol": 1e-8,
        "atol": 1e-8,
        "output_step_s": 0.05,
        "interpolation": "linear",
    }
    out = tmp_path / "sim" / "pitch_up.parquet"
    simulate_stage.run(
        cfg=cfg,
        aircraft=ARES,
        wingbody=paths["wingbody"],
        tail=paths["tail"],
        maneuvers=paths["maneuvers"],
        output=str(out),
        log=str(tmp_path / "job.log"),
        case="pitch_up",
    )
    frame, meta = read_parquet(out)
    assert len(frame) == 81 and frame.t_s.iloc[-1] == pytest.approx(4.0)
    assert {"t_s", "x_m", "h_m", "V_mps", "alpha_deg", "gamma_deg", "elevator_deg", "thrust_N", "in_database"} <= set(
        frame
    )
    assert meta["config"]["simulation"]["t_final_s"] == 4.0 and meta["config"]["case"] == "pitch_up"
    extra = meta["extra"]
    assert extra["status"] == simulate.COMPLETED and extra["left_database"] is False and extra["nfev"] > 0
    # an untrimmed point in the sequence: recorded as a status with an empty history, not a crash
    broken = sequences.copy()
    broken.loc[broken.index[broken.maneuver == "pitch_up"][3], "status"] = trim.NO_LIFT
    write_parquet(broken, paths["maneuvers"], artifact="trim/maneuvers", config_slice={})
    simulate_stage.run(
        cfg=cfg,
        aircraft=ARES,
        wingbody=paths["wingbody"],
        tail=paths["tail"],
        maneuvers=paths["maneuvers"],
        output=str(out),
        case="pitch_up",
    )
    frame, meta = read_parquet(out)
    assert len(frame) == 0 and meta["extra"]["status"] == simulate.INVALID and "untrimmed" in meta["extra"]["message"]
    with pytest.raises(ValueError, match="no maneuver 'loop'"):
        simulate_stage.run(
            cfg=cfg,
            aircraft=ARES,
            wingbody=paths["wingbody"],
            tail=paths["tail"],
            maneuvers=paths["maneuvers"],
            output=str(tmp_path / "x.parquet"),
            case="loop",
        )
