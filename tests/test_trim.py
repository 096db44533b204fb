"""Trim, (2.11)–(2.16): the triangular solve checked against the equations of motion."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from perchpipe.aero.tables import grid_values
from perchpipe.aircraft import loads as aircraft_loads
from perchpipe.flight import dynamics, trim
from perchpipe.stages.trim import schedules as trim_schedules


def test_static_margin_is_placed(model):
    c = aircraft_loads.Controls(boom_rad=np.radians(model.aircraft.nominal["boom_deg"]))
    x_np = aircraft_loads.neutral_point(model, c)
    x_cg = float(model.mass(c.boom_rad).x_cg_m)
    assert (x_np - x_cg) / model.mac == pytest.approx(model.aircraft.mass.static_margin, abs=2e-3)


def test_trimmed_points_are_equilibria_of_the_eom(model):
    """Independent of the trim algebra: the full EOM at each trim point has zero accelerations."""
    alpha = np.radians([1.0, 3.0, 6.0, 9.0])
    frame = trim.trim_points(model, alpha, np.radians(5.0), 0.0, np.radians(-15.0), np.radians(-15.0))
    assert (frame.status == trim.TRIMMED).all()
    for _, row in frame.iterrows():
        c = aircraft_loads.Controls(
            elevator_rad=np.radians(row.elevator_deg),
            flaperon_rad=np.radians(5.0),
            boom_rad=np.radians(-15.0),
            thrust_N=row.thrust_N,
        )
        a = np.radians(row.alpha_deg)
        rates = dynamics.body_rhs(model, dynamics.body_state(row.V_mps, a, 0.0, a), c)
        assert np.max(np.abs(rates[:3])) < 1e-8
        assert rates[5] == pytest.approx(0.0, abs=1e-9)  # level: h does not change


def test_trim_depends_on_speed_only_through_the_triangular_order(model):
    frame = trim.trim_points(model, np.radians([2.0, 4.0]), 0.0, 0.0, np.radians(-15.0), np.radians(-15.0))
    # eq. 15: W cos α = Q S (C_L cos α + C_D sin α); eq. 16: T = Q S (C_D cos α − C_L sin α) + W sin α
    W, S = model.aircraft.weight_N, model.S
    a = np.radians(frame.alpha_deg)
    Q = 0.5 * model.rho_kgpm3 * frame.V_mps**2
    np.testing.assert_allclose(Q * S * (frame.CL * np.cos(a) + frame.CD * np.sin(a)), W * np.cos(a), rtol=1e-12)
    np.testing.assert_allclose(
        frame.thrust_N, Q * S * (frame.CD * np.cos(a) - frame.CL * np.sin(a)) + W * np.sin(a), rtol=1e-10
    )


def test_untrimmable_points_are_recorded_with_a_status(model):
    free = trim.trim_points(model, np.radians([2.0, 6.0]), 0.0, 0.0, np.radians(-15.0), np.radians(-15.0))
    assert (free.elevator_deg < 5.0).all()  # these need less than +5° of ruddervator...
    frame = trim.trim_points(
        model,
        np.radians([2.0, 6.0]),
        0.0,
        0.0,
        np.radians(-15.0),
        np.radians(-15.0),
        elevator_limits_rad=(np.radians(5.0), np.radians(10.0)),
    )
    assert list(frame.status) == [trim.ELEVATOR_LIMIT, trim.ELEVATOR_LIMIT]  # ...so a +5..10° range fails
    assert len(frame) == 2 and np.all(np.abs(frame.cm_residual) > 1e-4)
    assert np.allclose(frame.elevator_deg, 5.0)  # the limit that came closest is kept
    low = trim.trim_points(
        model, np.radians([-4.5]), np.radians(-10.0), np.radians(-15.0), np.radians(-15.0), np.radians(-15.0)
    )
    assert low.status[0] == trim.NO_LIFT and np.isnan(low.V_mps[0])


def test_cruise_thrust_and_minimum_thrust_angle(model):
    """Ch. 2 §6: T/W about 1/10 and minimum thrust near α = 3-4°, on the synthetic database without
    parasite drag (0.03-0.15 and 1-6° accepted); parasite drag C_D0 then raises the thrust and moves
    the least-thrust α up, as C_L* = √(C_D0/K) of a parabolic polar requires."""
    grid = grid_values({"start": -2.0, "stop": 10.0, "step": 0.5})
    clean = dataclasses.replace(model, aircraft=dataclasses.replace(model.aircraft, parasite_drag_coefficient=0.0))
    sweeps = {}
    for name, m in (("clean", clean), ("dirty", model)):
        sweeps[name] = trim.sweep(m, grid, [0.0, 5.0])
    ok = sweeps["clean"][sweeps["clean"].status == trim.TRIMMED]
    cruise = ok[(ok.alpha_deg >= 2) & (ok.alpha_deg <= 6)]
    assert cruise.thrust_to_weight.between(0.03, 0.15).all()
    best = {name: trim.optimum_alphas(sw) for name, sw in sweeps.items()}
    assert model.aircraft.parasite_drag_coefficient > 0
    for flap in ("0", "5"):
        assert 1.0 <= best["clean"][flap]["alpha_min_thrust_deg"] <= 6.0
        assert best["clean"][flap]["alpha_min_power_deg"] >= best["clean"][flap]["alpha_min_thrust_deg"]
        assert best["dirty"][flap]["alpha_min_thrust_deg"] > best["clean"][flap]["alpha_min_thrust_deg"]
    both = sweeps["clean"].merge(sweeps["dirty"], on=["alpha_deg", "flaperon_deg"], suffixes=("_clean", "_dirty"))
    both = both[(both.status_clean == trim.TRIMMED) & (both.status_dirty == trim.TRIMMED)]
    assert (both.thrust_to_weight_dirty > both.thrust_to_weight_clean).all()


def test_pitch_up_slows_more_than_perch_initiation(model):
    """Fig. 2.12: the pitch-up reduces the trim speed more. (Its "much more ruddervator" is judged
    in the reproduction report: the boom's downward swing raises the static margin, docs/decisions.md.)"""
    schedules = {
        "perch_initiation": {
            "alpha_deg": [0.0, 5.0],
            "incidence_deg": [0.0, -5.0],
            "boom_deg": [-15.0, 45.0],
            "tail_incidence_deg": [-15.0, 45.0],
        },
        "pitch_up": {"alpha_deg": [0.0, 5.0], "boom_deg": [-15.0, -15.0], "tail_incidence_deg": [-15.0, -15.0]},
    }
    mv = trim.maneuvers(model, trim_schedules(schedules), 11)
    assert (mv.status == trim.TRIMMED).all()
    end = mv[mv.s == 1.0].set_index("maneuver")
    start = mv[mv.s == 0.0].set_index("maneuver")
    assert (end.V_mps < start.V_mps).all()
    assert end.V_mps["pitch_up"] < end.V_mps["perch_initiation"]
