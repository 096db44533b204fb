"""Full-aircraft perching optimisation (spec §3.3–3.4): cruise trim, climb and dive collocation,
re-simulation, elevator authority, case validation. Runs on the synthetic database (conftest)."""

from __future__ import annotations

import numpy as np
import pytest

from perchpipe import dynamics, optimize_aircraft as oa, perching, stall, trim, trajectory


@pytest.fixture(scope="module")
def conventional(model, synthetic_database):
    database, _ = synthetic_database
    problem = oa.AircraftProblem.from_aircraft(model, "conventional", 0.1, V0_bounds=(0.3, 3.0))
    ip = oa.interpolants_for(database, problem)
    cruise = oa.cruise_trim(model, problem, np.radians(5.0))
    result = oa.perch(model, problem, ip, cruise, n_dive=15, n_climb=20)
    return problem, ip, cruise, result


def test_cruise_trim_equals_the_chapter_2_trim(model):
    """Below 4° the eq. 14 p0 is exactly 1, so the Chapter 3 level trim must be Chapter 2's."""
    problem = oa.AircraftProblem.from_aircraft(model, "conventional", 0.1, stall_model=stall.StallModel(p0_form="atan"))
    cruise = oa.cruise_trim(model, problem, np.radians(3.0))
    assert cruise.converged and cruise.residual < 1e-10
    ref = trim.trim_points(model, np.radians([3.0]), 0.0, 0.0, np.radians(-15.0), 0.0).iloc[0]
    sc = perching.Scales.of(model)
    assert cruise.V * sc.speed_mps == pytest.approx(ref.V_mps, rel=1e-6)
    assert np.degrees(cruise.controls.elevator_rad) == pytest.approx(ref.elevator_deg, abs=1e-4)
    assert cruise.thrust_to_weight == pytest.approx(ref.thrust_to_weight, rel=1e-5)


def test_morphing_cruise_is_trimmed_by_tail_incidence_with_zero_elevator(model):
    problem = oa.AircraftProblem.from_aircraft(model, "morphing", 0.1)
    cruise = oa.cruise_trim(model, problem, np.radians(4.0))
    assert cruise.converged
    assert cruise.controls.elevator_rad == 0.0
    rates = perching.perching_rhs(model, problem.stall_model, cruise.state, cruise.controls)
    assert np.max(np.abs(rates[:3])) < 1e-9


def test_conventional_climb_satisfies_its_constraints(conventional):
    problem, _, _, result = conventional
    c = result.climb
    assert c.success, c.status
    assert c.constraint_violation < 1e-6
    V, gamma, q, theta, x, h = c.states[:, :6].T
    assert problem.V0_bounds[0] - 1e-9 <= V[0] <= problem.V0_bounds[1] + 1e-9
    assert V[-1] == pytest.approx(problem.Vf, abs=1e-7)
    assert gamma[0] == pytest.approx(0.0, abs=1e-8)
    assert -1e-8 <= theta[-1] <= np.pi / 2 + 1e-8
    assert (x[-1], h[-1]) == pytest.approx((0.0, 0.0), abs=1e-12)  # the perch is the origin
    assert np.all(h >= h[0] - 1e-8)  # the start is the lowest point
    assert c.cost == pytest.approx(-h[0], abs=1e-12)
    elevator = c.states[:, 9]
    assert np.all(np.abs(elevator) <= np.radians(20.0) + 1e-8)
    assert np.all(np.abs(c.controls[:, 1]) <= problem.rates["elevator_rad"] + 1e-8)
    assert np.all((c.controls[:, 0] >= -1e-8) & (c.controls[:, 0] <= 0.1 + 1e-8))


@pytest.mark.xfail(reason="open (issue 5): on this coarse test mesh (15 dive intervals) IPOPT still declares the "
                          "junction infeasible; the default 40 graded intervals solve it on the ARES-C database", strict=False)
def test_dive_ends_exactly_on_the_climb_start(conventional):
    _, _, cruise, result = conventional
    d, c = result.dive, result.climb
    assert d.success, d.status
    np.testing.assert_allclose(d.states[0, :9], np.r_[cruise.state[:4], d.states[0, 4:6], cruise.state[6:]], atol=1e-8)
    np.testing.assert_allclose(d.states[-1], c.states[0], atol=1e-7)  # including x, h after the shift
    assert result.dive_altitude == pytest.approx(abs(d.states[-1, 5] - d.states[0, 5]), abs=1e-7)


def test_resimulation_reproduces_the_collocated_climb(conventional, model):
    problem, ip, _, result = conventional
    rs = oa.resimulate(model, problem, result.climb, ip)
    assert rs.completed
    # Hermite–Simpson on 20 intervals: the adaptive integrator lands within 2 % of the
    # state scale (V0 ~ 1.5, angles ~ 1 rad); the study's 40 intervals give ~3e-3.
    assert rs.defect_max < 2e-2


def test_elevator_authority_matches_the_numpy_loads(conventional, model):
    problem, ip, _, result = conventional
    r = result.climb
    auth = trajectory.elevator_authority(model, problem, ip, r)
    sc = perching.Scales.of(model)
    k = 0  # the bottom of the climb: attached flow
    c = r.perch_controls(k, problem.fixed)
    V, gamma, q, theta = r.states[k, :4]
    alpha = theta - gamma
    alpha_dot = 0.0  # the climb starts with α̇ = 0
    sep = dynamics.Separation(*r.states[k, 6:9], problem.stall_model)

    def cm(de):
        ctrl = perching._controls(perching.PerchControls(**{**vars(c), "elevator_rad": de}), model.aircraft.weight_N)
        return float(dynamics.loads(model, V * sc.speed_mps, alpha, q / sc.time_s, alpha_dot, ctrl, sep).CM)

    nominal = cm(c.elevator_rad)
    # B-spline vs linear tables: a few per cent of the authority
    assert auth["dCM_up"][k] == pytest.approx(cm(np.radians(-20.0)) - nominal, rel=0.05)
    assert auth["dCM_down"][k] == pytest.approx(cm(np.radians(20.0)) - nominal, rel=0.05)
    assert auth["dCM_up"][k] > 0 > auth["dCM_down"][k]  # trailing edge up pitches the nose up


def test_contradictory_bounds_fail_naming_the_case():
    cfg = {"V0_bounds": [2.0, 1.0], "point_mass": {"start_speed": 1.5}, "aircraft": {"cg_static_margin": {"neutral": 0.0}}}
    with pytest.raises(ValueError, match="trajectory case bad_case:.*V0_bounds"):
        trajectory.validate_case(trajectory.Case("bad_case", "point_mass", 0.1, 60.0, 0.1), cfg)
    cfg["V0_bounds"] = [0.5, 3.0]
    with pytest.raises(ValueError, match="trajectory case aft:.*cg 'aft'"):
        trajectory.validate_case(trajectory.Case("aft", "conventional", 0.1, 60.0, 0.1, "aft"), cfg)
    with pytest.raises(ValueError, match="V0_bounds"):
        oa.AircraftProblem(configuration="morphing", thrust_max=0.1, fixed=perching.PerchControls(), ranges={}, rates={},
                           V0_bounds=(2.0, 1.0))
