"""Full-aircraft perching optimisation (spec §3.3–3.4): cruise trim, climb and dive collocation,
re-simulation, elevator authority, case validation. Runs on the synthetic database (conftest)."""

from __future__ import annotations

from dataclasses import replace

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


def test_joint_perch_starts_at_cruise_and_joins_the_phases(conventional):
    problem, _, cruise, result = conventional
    d, c = result.dive, result.climb
    assert result.method == "joint" and result.success, (d.status, c.status, result.joint_status)
    assert c.constraint_violation < 1e-6
    # the dive starts on the cruise trim (any x, h) and ends exactly on the climb's start
    np.testing.assert_allclose(d.states[0, :9], np.r_[cruise.state[:4], d.states[0, 4:6], cruise.state[6:]], atol=1e-8)
    np.testing.assert_allclose(d.states[-1], c.states[0], atol=1e-8)
    assert c.states[0, 1] == pytest.approx(0.0, abs=1e-9)  # the junction is the lowest point, γ = 0
    h = np.r_[d.states[:, 5], c.states[:, 5]]
    assert h.min() >= c.states[0, 5] - 1e-8
    assert result.undershoot == pytest.approx(-c.states[0, 5], abs=1e-10)
    assert result.dive_altitude == pytest.approx(d.states[0, 5] - d.states[-1, 5], abs=1e-8)
    assert result.climb_only is not None and result.climb_only.success


def test_joint_perch_resimulates_from_cruise_to_the_perch(conventional, model):
    """RK45 from the cruise state through the dive's controls, then the climb's, must arrive at
    the perch: the joint optimum is a flyable manoeuvre, not just a pair of feasible phases."""
    problem, ip, cruise, result = conventional
    rd = oa.resimulate(model, problem, result.dive, ip)
    assert rd.completed and rd.defect_max < 2e-2
    climb_from_sim = replace(result.climb, states=np.vstack([rd.final_state, result.climb.states[1:]]))
    rc = oa.resimulate(model, problem, climb_from_sim, ip)
    assert rc.completed and rc.defect_max < 4e-2  # the two phases' transcription errors add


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
    cfg = {"V0_bounds": [2.0, 1.0], "point_mass": {"start_speeds": [1.5]}, "aircraft": {"cg_static_margin": {"neutral": 0.0}}}
    with pytest.raises(ValueError, match="trajectory case bad_case:.*V0_bounds"):
        trajectory.validate_case(trajectory.Case("bad_case", "point_mass", 0.1, 60.0, 0.1), cfg)
    cfg["V0_bounds"] = [0.5, 3.0]
    with pytest.raises(ValueError, match="trajectory case aft:.*cg 'aft'"):
        trajectory.validate_case(trajectory.Case("aft", "conventional", 0.1, 60.0, 0.1, "aft"), cfg)
    with pytest.raises(ValueError, match="V0_bounds"):
        oa.AircraftProblem(configuration="morphing", thrust_max=0.1, fixed=perching.PerchControls(), ranges={}, rates={},
                           V0_bounds=(2.0, 1.0))


def test_a_worse_solve_falls_back_to_the_nested_optimum_as_is(conventional, model, tmp_path):
    """A case whose solves all end above its nested predecessor's optimum (a feasible point of
    it) keeps that optimum, labelled as such: the T/W and α_max sweeps stay monotone."""
    import logging

    from perchpipe.io import read_parquet, write_parquet

    problem, ip, cruise, result = conventional
    sc = perching.Scales.of(model)
    auth = {ph: trajectory.elevator_authority(model, problem, ip, r) for ph, r in (("dive", result.dive), ("climb", result.climb))}
    path = tmp_path / "lower.parquet"
    record = {"name": "lower", "kind": "conventional", "success": True, "dive_success": True,
              "undershoot": result.undershoot, "dive_altitude": result.dive_altitude}
    write_parquet(trajectory._frame_aircraft(result, sc, auth), str(path), artifact="trajectories/case",
                  config_slice={}, extra={"record": record})
    case = trajectory.Case("higher", "conventional", 0.2, 60.0, 0.1)
    worse = replace(result, climb=replace(result.climb, cost=result.undershoot + 0.1))
    loaded = [(str(path), *read_parquet(path))]
    best, start = trajectory._no_worse_than_nested(worse, "cold", case, problem, cruise, loaded, logging.getLogger())
    assert start == f"as is from {path}"
    assert best.success and best.undershoot == pytest.approx(result.undershoot)
    assert best.climb.status.startswith("nested optimum, as is")
    np.testing.assert_allclose(best.climb.states[:, :9], result.climb.states[:, :9], atol=1e-12)
    better = replace(result, climb=replace(result.climb, cost=result.undershoot - 0.1))
    assert trajectory._no_worse_than_nested(better, "cold", case, problem, cruise, loaded, logging.getLogger())[1] == "cold"
