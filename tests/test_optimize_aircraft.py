"""Full-aircraft perching optimisation (Sections 3.3–3.4): cruise trim, climb and dive collocation,
re-simulation, elevator authority, case validation. Runs on the synthetic database (conftest)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from perchpipe.aero import stall
from perchpipe.aircraft import loads as aircraft_loads
from perchpipe.flight import perching, trim
from perchpipe.ocp import aircraft, mixing, perch, refinement, resimulation
from perchpipe.ocp.settings import RefinementSettings, SolverSettings, TranscriptionSettings
from perchpipe.stages.trajectory import cases as tr_cases
from perchpipe.stages.trajectory import solve as tr_solve

#: the small meshes of these tests (the study's: 40 + 30 intervals)
SMALL = TranscriptionSettings(n_climb=20, n_dive=15)


def system(model, problem, r, ip):
    return resimulation.aircraft_system(model, problem, r, ip)


@pytest.fixture(scope="module")
def conventional(model, synthetic_database):
    database, _ = synthetic_database
    problem = aircraft.AircraftProblem.from_aircraft(model, "conventional", 0.1, V0_bounds=(0.3, 3.0))
    ip = aircraft.interpolants_for(database, problem)
    cruise = aircraft.cruise_trim(model, problem, np.radians(5.0))
    first = perch.perch(model, problem, ip, cruise, SMALL, SolverSettings())
    result = perch.refine_perch(
        model, problem, ip, cruise, first, SMALL, SolverSettings(), RefinementSettings(max_passes=4)
    )
    return problem, ip, cruise, result


def test_cruise_trim_equals_the_chapter_2_trim(model):
    """Below 4° the eq. 14 p0 is exactly 1, so the Chapter 3 level trim must be Chapter 2's."""
    problem = aircraft.AircraftProblem.from_aircraft(
        model, "conventional", 0.1, stall_model=stall.StallModel(p0_form="atan")
    )
    cruise = aircraft.cruise_trim(model, problem, np.radians(3.0))
    assert cruise.converged and cruise.residual < 1e-10
    ref = trim.trim_points(model, np.radians([3.0]), 0.0, 0.0, np.radians(-15.0), np.radians(-15.0)).iloc[0]
    sc = perching.Scales.of(model)
    assert cruise.V * sc.speed_mps == pytest.approx(ref.V_mps, rel=1e-6)
    assert np.degrees(cruise.controls.elevator_rad) == pytest.approx(ref.elevator_deg, abs=1e-4)
    assert cruise.thrust_to_weight == pytest.approx(ref.thrust_to_weight, rel=1e-5)


def test_morphing_ranges_are_table_3_1_or_the_database(model, synthetic_database):
    """Table 3.1 allows ±90° of wing incidence and boom (the default); ``within_database``
    narrows them to what the tables cover (Table 2.1)."""
    database, _ = synthetic_database
    wb = database.wingbody
    inside = aircraft.AircraftProblem.from_aircraft(model, "morphing", 0.1, within_database=True)
    wide = aircraft.AircraftProblem.from_aircraft(model, "morphing", 0.1)
    for name, column in (("incidence_rad", "incidence_deg"), ("boom_rad", "boom_deg")):
        lo, hi = np.degrees(inside.ranges[name])
        assert (lo, hi) == pytest.approx(
            (
                max(wb[column].min(), np.degrees(wide.ranges[name][0])),
                min(wb[column].max(), np.degrees(wide.ranges[name][1])),
            )
        )
    assert np.degrees(wide.ranges["incidence_rad"]).tolist() == pytest.approx([-90.0, 90.0])
    assert np.degrees(wide.ranges["boom_rad"]).tolist() == pytest.approx([-15.0, 90.0])
    assert inside.ranges["tail_incidence_rad"] == wide.ranges["tail_incidence_rad"]


def test_morphing_cruise_is_trimmed_by_tail_incidence_with_zero_elevator(model):
    problem = aircraft.AircraftProblem.from_aircraft(model, "morphing", 0.1)
    cruise = aircraft.cruise_trim(model, problem, np.radians(4.0))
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
    assert problem.V0_bounds[0] - 1e-7 <= V[0] <= problem.V0_bounds[1] + 1e-7
    assert V[-1] == pytest.approx(problem.Vf, abs=1e-7)
    assert gamma[0] == pytest.approx(0.0, abs=1e-8)
    # inequalities hold to IPOPT's tolerance (1e-8 on the scaled problem; a bound is met to ~1e-7)
    ineq = 1e-7
    assert -ineq <= theta[-1] <= np.pi / 2 + ineq
    assert (x[-1], h[-1]) == pytest.approx((0.0, 0.0), abs=1e-12)  # the perch is the origin
    assert np.all(h >= h[0] - ineq)  # the start is the lowest point
    assert c.cost == pytest.approx(-h[0], abs=1e-12)
    elevator = c.states[:, 9]
    assert np.all(np.abs(elevator) <= np.radians(20.0) + ineq)
    assert np.all(np.abs(c.controls[:, 1]) <= problem.rates["elevator_rad"] + ineq)
    assert np.all((c.controls[:, 0] >= -ineq) & (c.controls[:, 0] <= 0.1 + ineq))


def test_joint_perch_starts_in_level_trim_and_joins_the_phases(conventional, model):
    problem, ip, cruise, result = conventional
    d, c = result.dive, result.climb
    assert result.method == "joint" and result.success, (d.status, c.status, result.joint_status)
    assert c.constraint_violation < 1e-6
    # the dive starts in straight, level, trimmed flight (Section 3.4, dive_start="trim"): with
    # the start's controls held, nothing but x changes; the numpy model agrees up to its
    # linear tables (the NLP's are B-splines)
    assert d.states[0, 1] == pytest.approx(0.0, abs=1e-9)
    rate = system(model, problem, d, ip).rhs(0.0, d.states[0])
    assert rate[4] == pytest.approx(d.states[0, 0], rel=1e-9)  # ẋ = V
    np.testing.assert_allclose(np.delete(rate, 4), 0.0, atol=1e-7)
    start = d.perch_controls(0, problem.fixed)
    numpy_rate = perching.perching_rhs(model, problem.stall_model, d.states[0, :9], start)
    # V̇, γ̇ within 5e-3; q̇ within 3e-2 (2.4e-2 measured: C_M of linear against B-spline tables)
    np.testing.assert_allclose(numpy_rate[[0, 1, 3]], 0.0, atol=5e-3)
    assert abs(numpy_rate[2]) < 3e-2
    assert 0.0 <= d.controls[0, 0] <= problem.thrust_max + 1e-7  # to IPOPT's tolerance
    assert d.t_final <= 4.0 + 1e-7  # dive_max_time
    # the quasi-steady acceleration from cruise is along the trim curve: cruise is trimmed too
    assert cruise.converged
    np.testing.assert_allclose(d.states[-1], c.states[0], atol=1e-8)
    assert c.states[0, 1] == pytest.approx(0.0, abs=1e-9)  # the junction is the lowest point, γ = 0
    h = np.r_[d.states[:, 5], c.states[:, 5]]
    assert h.min() >= c.states[0, 5] - 1e-7
    assert result.undershoot == pytest.approx(-c.states[0, 5], abs=1e-10)
    assert result.dive_altitude == pytest.approx(d.states[0, 5] - d.states[-1, 5], abs=1e-8)
    # the dive descends (γ ≤ 0 at nodes and midpoints), so h never rises from node to node (the
    # Hermite–Simpson quadrature of V sin γ ≤ 0), its start is its highest node and the dive altitude
    # is the whole height it spends: no climb before the dive (decisions.md)
    assert d.states[:, 1].max() <= 1e-7
    nodes_h = d.states[0::2, 5]
    assert np.all(np.diff(nodes_h) <= 1e-7) and nodes_h.max() <= nodes_h[0] + 1e-7
    assert result.climb_only is not None and result.climb_only.success


@pytest.mark.parametrize("phase", ["climb", "dive"])
def test_joint_perch_is_accurate_interval_by_interval(conventional, model, phase):
    """RK45 from each mesh node under the optimum's controls lands on the next node: the joint
    optimum obeys the equations of motion, mixing states included. (Open-loop RK45 over the
    whole dive is no such check: this aircraft is statically neutral, so the open loop
    diverges from any discretisation error.)"""
    problem, ip, cruise, result = conventional
    r = getattr(result, phase)
    d = resimulation.local_defects(system(model, problem, r, ip))
    print(phase, "local defect max per state", d.max(axis=0), r.extra["mesh_refinement"])
    assert d.shape == (r.extra["n_intervals"], 10)
    assert r.extra["mesh_refinement"]["met"]
    assert d[:, :6].max() < 1e-2, d[:, :6].max(axis=0)  # V, γ, q, θ, x, h
    assert d[:, 6:9].max() < 5e-2, d[:, 6:9].max(axis=0)  # the mixing states


def test_mesh_refinement_splits_exactly_the_intervals_above_the_target():
    tau = np.array([0.0, 0.25, 0.5, 1.0])
    defects = np.zeros((3, 10))
    defects[0, 2] = 0.6e-2  # q: above half the flight tolerance
    defects[1, 7] = 2e-2  # a mixing state: below half its tolerance
    defects[2, 9] = 1.0  # an actuator angle: not a checked state
    assert refinement.refine_mesh(tau, defects, (1e-2, 5e-2)) is None  # every interval within tolerance
    defects[2, 5] = 1.5e-2  # h: above tolerance
    np.testing.assert_allclose(refinement.refine_mesh(tau, defects, (1e-2, 5e-2)), [0.0, 0.125, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(refinement.defect_ratio(defects, (1e-2, 5e-2)), [0.6, 0.4, 1.5])


def test_mesh_refinement_records_each_mesh(conventional):
    _, _, _, result = conventional
    rec = result.climb.extra["mesh_refinement"]
    assert rec is result.dive.extra["mesh_refinement"] or rec == result.dive.extra["mesh_refinement"]
    meshes = rec["meshes"]
    assert [m["pass"] for m in meshes] == list(range(len(meshes)))
    assert all(b["n_dive"] >= a["n_dive"] and b["n_climb"] >= a["n_climb"] for a, b in zip(meshes, meshes[1:]))
    last = meshes[-1]
    assert (last["n_dive"], last["n_climb"]) == (result.dive.extra["n_intervals"], result.climb.extra["n_intervals"])
    assert last["undershoot"] == pytest.approx(result.undershoot, abs=1e-12)
    print([(m["n_dive"], m["n_climb"], m["dive_defect"], m["undershoot"]) for m in meshes])


def test_resimulation_reproduces_the_collocated_climb(conventional, model):
    problem, ip, _, result = conventional
    rs = resimulation.resimulate(system(model, problem, result.climb, ip))
    assert rs.completed
    # Hermite–Simpson on 20 intervals: the adaptive integrator lands within 2 % of the
    # state scale (V0 ~ 1.5, angles ~ 1 rad); the study's 40 intervals give ~3e-3.
    assert rs.defect_max < 2e-2


def test_elevator_authority_matches_the_numpy_loads(conventional, model):
    problem, ip, _, result = conventional
    r = result.climb
    auth = tr_solve.elevator_authority(model, problem, ip, r)
    sc = perching.Scales.of(model)
    k = 0  # the bottom of the climb: attached flow
    c = r.perch_controls(k, problem.fixed)
    V, gamma, q, theta = r.states[k, :4]
    alpha = theta - gamma
    alpha_dot = 0.0  # the climb starts with α̇ = 0
    sep = aircraft_loads.Separation(*r.states[k, 6:9], problem.stall_model)

    def cm(de):
        ctrl = perching._controls(
            perching.PerchControls(**{**vars(c), "elevator_rad": de}),
            model.aircraft.weight_N,
            perching.Scales.of(model).time_s,
        )
        return float(aircraft_loads.loads(model, V * sc.speed_mps, alpha, q / sc.time_s, alpha_dot, ctrl, sep).CM)

    nominal = cm(c.elevator_rad)
    # B-spline vs linear tables: a few per cent of the authority
    assert auth["dCM_up"][k] == pytest.approx(cm(np.radians(-20.0)) - nominal, rel=0.05)
    assert auth["dCM_down"][k] == pytest.approx(cm(np.radians(20.0)) - nominal, rel=0.05)
    assert auth["dCM_up"][k] > 0 > auth["dCM_down"][k]  # trailing edge up pitches the nose up


def test_contradictory_bounds_fail_naming_the_case():
    cfg = {
        "V0_bounds": [2.0, 1.0],
        "aircraft": {"cg_static_margin": {"neutral": 0.0}},
    }
    with pytest.raises(ValueError, match="trajectory case bad_case:.*V0_bounds"):
        tr_cases.validate_case(tr_cases.Case("bad_case", "point_mass", 0.1, 60.0, 0.1), cfg)
    cfg["V0_bounds"] = [0.5, 3.0]
    with pytest.raises(ValueError, match="trajectory case aft:.*cg 'aft'"):
        tr_cases.validate_case(tr_cases.Case("aft", "conventional", 0.1, 60.0, 0.1, "aft"), cfg)
    with pytest.raises(ValueError, match="V0_bounds"):
        aircraft.AircraftProblem(
            configuration="morphing",
            thrust_max=0.1,
            fixed=perching.PerchControls(),
            ranges={},
            rates={},
            V0_bounds=(2.0, 1.0),
        )


def test_aircraft_search_round_trips_a_perch_and_names_its_active_bounds(conventional):
    """A perch survives the batch artifact's encoding exactly; the bounds named active are the
    ones the trajectory touches: a dive stretched to its time bound and a start moved onto the V0
    bound are flagged as the NLP's own (artificial) bounds, the rest as they are."""
    from perchpipe.ocp import aircraft_search

    problem, ip, cruise, result = conventional
    back = aircraft_search.decode(aircraft_search.encode(result), problem, cruise)
    for a, b in ((result.dive, back.dive), (result.climb, back.climb)):
        np.testing.assert_array_equal(a.states, b.states)
        np.testing.assert_array_equal(a.controls, b.controls)
        assert (a.t_final, a.cost, a.status) == (b.t_final, b.cost, b.status)
    problem = replace(problem, dive_max_time=100.0, V0_bounds=(0.1, 9.0))  # bounds the fixture's optimum is off
    base = set(aircraft_search.active_bounds(problem, result))
    assert not base & {"dive_time_max", "V0_max", "V0_min"}
    stretched = replace(result, dive=replace(result.dive, t_final=problem.dive_max_time))
    states = result.climb.states.copy()
    states[0, 0] = problem.V0_bounds[1]
    moved = replace(result, climb=replace(result.climb, states=states))
    assert set(aircraft_search.active_bounds(problem, stretched)) == base | {"dive_time_max"}
    assert "V0_max" in aircraft_search.active_bounds(problem, moved)
    assert {"dive_time_max", "V0_max"} <= set(aircraft_search.ARTIFICIAL_BOUNDS)
    alpha = np.concatenate([result.dive.alpha, result.climb.alpha])
    assert ("alpha_max" in base) == bool(np.max(np.abs(alpha)) >= problem.alpha_max_rad * (1 - 1e-4))
    solve = aircraft_search.as_solve(problem, result)
    assert solve.objective >= result.undershoot + problem.dive_weight * result.dive_altitude


def test_the_dive_restarts_keep_the_best_and_every_restart_dives_down(conventional, model):
    """The aircraft's dive restarts (two level dives, the climb kept) are two fine solves in the
    local-optimum table (``dive_restart``, their parent named); the best returned is the input
    unless a converged restart beats it by more than the tolerance, and its dive descends (γ ≤ 0)."""
    from perchpipe.ocp import aircraft_search

    problem, ip, cruise, result = conventional
    adapter = aircraft_search.AircraftSearch(
        model,
        problem,
        ip,
        cruise,
        {"coarse": SMALL, "fine": SMALL},
        {"coarse": SolverSettings(), "fine": SolverSettings()},
    )
    incumbent = aircraft_search.as_solve(problem, result)
    best, rows, times = aircraft_search.restart_dive(adapter, incumbent, 100, 7, 1e-3)
    assert [r["source"] for r in rows] == ["dive_restart"] * 2 and [r["start"] for r in rows] == [100, 101]
    assert all(r["parent"] == 7 and r["stage"] == "fine" for r in rows) and len(times) == 2
    better = [r for r in rows if r["success"] and r["objective"] < incumbent.objective - 1e-3]
    if better:
        assert best.objective == pytest.approx(min(r["objective"] for r in better))
    else:
        assert best is incumbent
    assert any(r["success"] for r in rows)
    assert best.solution.dive.states[:, 1].max() <= 1e-7


def test_designed_starts_span_the_design_and_respect_table_3_1(conventional):
    """Designed guesses start the climb at the designed V0 (within the V0 bounds), hold each actuator
    inside its range, and differ from one design point to the next."""
    from perchpipe.ocp import aircraft_search, search

    problem, ip, cruise, result = conventional
    d = len(aircraft_search.FLIGHT_DIMENSIONS) + len(problem.actuators)
    points = search.design(search.SearchSettings(8, 1, 1, 0, 1, 0.1, 1e-3, 4), d)
    guesses = [aircraft_search.designed_guess(problem, cruise, u) for u in points]
    V0 = [g.climb.states[0, 0] for g in guesses]
    assert len(set(np.round(V0, 9))) == len(V0)
    lo, hi = problem.V0_bounds
    assert all(lo <= v <= hi for v in V0)
    S = problem.states
    for g in guesses:
        np.testing.assert_allclose(g.dive.states[-1, :9], g.climb.states[0, :9], atol=1e-9)
        for name in problem.actuators:
            for ph in (g.dive, g.climb):
                a, b = problem.ranges[name]
                assert np.all((ph.states[:, S[name]] >= a - 1e-12) & (ph.states[:, S[name]] <= b + 1e-12))


def test_morphing_lookup_sliced_at_zero_elevator_equals_the_full_tail_spline(model, synthetic_database):
    """The morphing NLP holds δe = 0, so its tail spline is the 1-D slice at the δe = 0 node; a
    tensor-product interpolating spline restricted to a node line is the 1-D interpolant of that
    line, so the slice must equal the 2-D spline there. The authority lookup keeps δe free."""
    database, _ = synthetic_database
    problem = aircraft.AircraftProblem.from_aircraft(model, "morphing", 0.1)
    sliced = aircraft.interpolants_for(database, problem)
    full = aircraft.interpolants_for(database, problem, free_elevator=True)
    alpha_t = np.linspace(-25.0, 25.0, 41)  # degrees, beyond the grid on both sides
    at_zero = np.array([[a, 0.0] for a in alpha_t]).T
    assert np.allclose(np.array(sliced["tail"](at_zero)), np.array(full["tail"](at_zero)), rtol=0, atol=1e-10)
    deflected = at_zero.copy()
    deflected[1] = 10.0
    assert np.array_equal(np.array(sliced["tail"](deflected)), np.array(sliced["tail"](at_zero)))  # δe ignored
    assert not np.allclose(np.array(full["tail"](deflected)), np.array(full["tail"](at_zero)))


@pytest.mark.parametrize("h_over_tau", [0.1, 1.0, 30.0])
def test_exponential_mixing_step_is_the_exact_solution(h_over_tau):
    """The mixing-state transcription integrates τ ṗ = p0(t) − p exactly for p0 linear in t
    (checked against RK45 at rtol 1e-11), at the node (s = h) and the midpoint (s = h/2)."""
    from scipy.integrate import solve_ivp

    tau, p_start, p0_start, p0_end = 0.15, 0.9, 0.7, 0.2
    h = h_over_tau * tau
    sol = solve_ivp(
        lambda t, p: (p0_start + (p0_end - p0_start) * t / h - p) / tau,
        (0.0, h),
        [p_start],
        method="RK45",
        rtol=1e-11,
        atol=1e-13,
        t_eval=[0.5 * h, h],
    )
    ours = [mixing.exponential_mixing(p_start, p0_start, p0_end, tau, h, s) for s in (0.5 * h, h)]
    np.testing.assert_allclose(ours, sol.y[0], rtol=0, atol=1e-9)


def test_exponential_mixing_step_is_l_stable():
    """Over steps much longer than τ the state relaxes onto p0 and never leaves [0, 1]
    (Hermite–Simpson's amplification (1 + z/2 + z²/12)/(1 − z/2 + z²/12) tends to 1 there: it rings)."""
    h = np.array([1.0, 10.0, 100.0])
    p = mixing.exponential_mixing(1.0, 1.0, 0.0, tau=0.01, h=h, s=h)
    assert np.all((p >= 0.0) & (p <= 1.0))
    np.testing.assert_allclose(p, 0.01 / h, rtol=1e-12)  # the lag τ·|dp0/dt| behind p0 = 0


def test_mesh_refinement_reduces_the_defects_it_splits(conventional, model):
    """Ten times tighter tolerances than the study's: the refined meshes have smaller
    per-interval defects, and the undershoot barely moves (the climb was already resolved)."""
    problem, ip, cruise, result = conventional
    tight = perch.refine_perch(
        model, problem, ip, cruise, result, SMALL, SolverSettings(), RefinementSettings((1e-3, 5e-3), max_passes=2)
    )
    meshes = tight.climb.extra["mesh_refinement"]["meshes"]
    print([(m["n_dive"], m["n_climb"], m["dive_defect"], m["climb_defect"], m["undershoot"]) for m in meshes])
    assert len(meshes) >= 2 and meshes[-1]["n_climb"] > meshes[0]["n_climb"]

    def worst(m):
        return max(
            m["climb_defect"]["flight"] / 1e-3,
            m["climb_defect"]["mixing"] / 5e-3,
            m["dive_defect"]["flight"] / 1e-3,
            m["dive_defect"]["mixing"] / 5e-3,
        )

    assert worst(meshes[-1]) < 0.5 * worst(meshes[0])
    assert tight.undershoot == pytest.approx(result.undershoot, abs=5e-3)


def test_lexicographic_dive_holds_the_undershoot_and_shortens_the_dive(conventional, model):
    """The second stage (Section 3.4's priority): the undershoot stays within its tolerance of the
    weighted optimum, the dive altitude does not rise, and it falls further as the tolerance
    widens; where the dive still takes altitude the undershoot cap is active (else the NLP could
    shorten the dive more); the refinement record gains the new optimum's measured defects."""
    problem, ip, cruise, result = conventional
    dives = []
    for tolerance in (1e-4, 1e-3):
        lex, rec = perch.lexicographic_dive(
            model, problem, ip, cruise, result, SMALL, SolverSettings(), tolerance=tolerance
        )
        assert rec["undershoot_cap"] == pytest.approx(result.undershoot + tolerance, abs=1e-12)
        assert rec["status"] == "Solve_Succeeded"
        assert lex.undershoot <= rec["undershoot_cap"] + 1e-7
        assert lex.dive_altitude <= result.dive_altitude + 1e-9
        if rec["used"] and lex.dive_altitude > 1e-6:
            assert lex.undershoot == pytest.approx(rec["undershoot_cap"], abs=1e-6)
        np.testing.assert_allclose(lex.climb.states[-1, 4:6], 0.0, atol=1e-9)  # the perch at the origin
        np.testing.assert_allclose(lex.dive.states[-1], lex.climb.states[0], atol=1e-7)  # the phases joined
        if rec["used"]:
            entry = lex.climb.extra["mesh_refinement"]["meshes"][-1]
            assert entry["stage"] == "lexicographic"
            assert entry["undershoot"] == pytest.approx(lex.undershoot, abs=1e-12)
            assert entry["dive_defect"]["flight"] == pytest.approx(
                float(resimulation.local_defects(system(model, problem, lex.dive, ip))[:, :6].max()), rel=1e-6
            )
        dives.append(lex.dive_altitude)
    print(result.undershoot, result.dive_altitude, dives)
    assert dives[1] <= dives[0] + 1e-6


def test_one_collocation_phase_serves_every_problem(model, synthetic_database, monkeypatch):
    """The point-mass climb and dive and the aircraft's climb, dive and joint problem are all
    built from the one :class:`~perchpipe.ocp.transcription.CollocationPhase`, states by name
    (built on tiny meshes; IPOPT stopped at its first iterate)."""
    from perchpipe.flight.point_mass import point_mass_aero
    from perchpipe.ocp import aircraft_phases, point_mass, transcription

    built = []
    original = transcription.CollocationPhase.__init__

    def record(self, *args, **kwargs):
        original(self, *args, **kwargs)
        built.append(self)

    monkeypatch.setattr(transcription.CollocationPhase, "__init__", record)
    stop = SolverSettings(ipopt_options={"ipopt.max_iter": 0})
    tiny = TranscriptionSettings(n_climb=4, n_dive=3)
    pm_problem = point_mass.ClimbProblem(V0=2.0, thrust_max=0.1, aero=point_mass_aero())
    point_mass.climb_collocation(pm_problem, tiny, stop)
    point_mass.dive_collocation(pm_problem, np.radians(6.0), tiny, stop)
    pm_phases = list(built)
    assert [p.N for p in pm_phases] == [4, 3]
    for p in pm_phases:
        assert p.states.names == ("V", "gamma", "x", "h") and p.controls.names == ("alpha", "thrust")
        assert p.state("h").shape == (1, p.N + 1) and p.state_mid("V").shape == (1, p.N)
    database, _ = synthetic_database
    problem = aircraft.AircraftProblem.from_aircraft(model, "conventional", 0.1, V0_bounds=(0.3, 3.0))
    ip = aircraft.interpolants_for(database, problem)
    cruise = aircraft.cruise_trim(model, problem, np.radians(5.0))
    c = aircraft_phases.climb(model, problem, ip, cruise, tiny, stop)
    d = aircraft_phases.dive(model, problem, ip, cruise, c, tiny, stop, exact=False)
    perch.perch_joint(model, problem, ip, cruise, aircraft.PerchResult(d, c, cruise), tiny, stop)
    ac_phases = built[len(pm_phases) :]
    assert [p.N for p in ac_phases] == [4, 3, 3, 4]  # climb, soft dive, then the joint's dive and climb
    for p in ac_phases:
        assert p.states.names == perching.STATE + ("elevator_rad",)
        assert p.controls.names == ("thrust_to_weight", "d_elevator_rad")
        assert p.states["p_tail"] == 8
    assert c.state("p_tail").shape == (2 * 4 + 1,) and c.control("d_elevator_rad").shape == (2 * 4 + 1,)


def test_one_resimulation_judges_point_mass_and_aircraft(conventional, model):
    """One :func:`~perchpipe.ocp.resimulation.resimulate` for both vehicles: every point-mass
    state is judged, of the aircraft the flight states V, γ, q, θ, x, h (not the mixing states)."""
    from perchpipe.flight.point_mass import point_mass_aero
    from perchpipe.ocp import point_mass

    problem, ip, _, result = conventional
    pm_problem = point_mass.ClimbProblem(V0=2.0, aero=point_mass_aero())
    r = point_mass.climb_collocation(pm_problem, TranscriptionSettings(n_climb=20), SolverSettings())
    for sys_, n_judged in (
        (resimulation.point_mass_system(pm_problem, r), 4),
        (system(model, problem, result.climb, ip), 6),
    ):
        rs = resimulation.resimulate(sys_)
        assert isinstance(rs, resimulation.Resimulation) and rs.completed
        assert len(sys_.judged) == n_judged
        assert rs.defect_max == pytest.approx(float(rs.defect[list(sys_.judged)].max()))
