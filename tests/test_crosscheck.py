"""The dissertation's global method as a cross-check (perchpipe.ocp.shooting.climb_shooting_search,
perchpipe.ocp.aircraft_shooting, perchpipe.stages.crosscheck): random starts, the aircraft
shooting's model and integrator against independent references, and the point-mass search
against collocation from its own cold guesses (never from a collocation optimum)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from perchpipe.flight import perching
from perchpipe.flight import point_mass as fpm
from perchpipe.ocp import aircraft, aircraft_shooting, shooting
from perchpipe.ocp import point_mass as pm
from perchpipe.ocp.aircraft_phases import casadi_rhs
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings
from perchpipe.ocp.transcription import graded_mesh
from perchpipe.stages import crosscheck

BOUNDS = [(0.05, 50.0), (-1.0, 1.0), (-1.0, 1.0), (0.0, 0.1)]


def test_random_starts_are_reproducible_distinct_and_inside_the_bounds():
    a, seeds_a = shooting.random_starts(BOUNDS, (0.5, 20.0), 4, seed=7)
    b, seeds_b = shooting.random_starts(BOUNDS, (0.5, 20.0), 4, seed=7)
    c, _ = shooting.random_starts(BOUNDS, (0.5, 20.0), 4, seed=8)
    assert all(np.array_equal(x, y) for x, y in zip(a, b)) and seeds_a == seeds_b
    assert not any(np.allclose(x, y) for x, y in zip(a, c))
    assert min(np.min(np.abs(a[i] - a[j])) for i in range(4) for j in range(i)) > 0  # every component differs
    assert len(set(seeds_a)) == 4
    stacked = np.array(a)
    assert np.all(stacked[:, 0] >= 0.5) and np.all(stacked[:, 0] <= 20.0)
    for k, (lo, hi) in enumerate(BOUNDS[1:], start=1):
        assert np.all(stacked[:, k] >= lo) and np.all(stacked[:, k] <= hi)


def test_casadi_pchip_is_scipys():
    """The aircraft shooting's PCHIP (written in CasADi for exact gradients) against scipy's, with
    a flat stretch, an extremum and a monotone run, and its first two derivatives."""
    import casadi as ca

    tau = graded_mesh(7, 0.5)
    y = np.array([0.0, 0.3, 0.3, -0.2, 0.5, 0.6, 0.65, -0.1])
    ref = PchipInterpolator(tau, y)
    at = np.linspace(0.0, 1.0, 97)
    for order in (0, 1, 2):
        ours = np.array(aircraft_shooting.pchip_at(tau, ca.DM(y), at, order)).ravel()
        assert ours == pytest.approx(ref.derivative(order)(at) if order else ref(at), abs=1e-9)
    t = ca.SX.sym("t")
    f = ca.Function("f", [t], [aircraft_shooting.pchip_at(tau, ca.DM(y), t)])
    assert [float(f(v)) for v in at] == pytest.approx(ref(at), abs=1e-12)


def test_verdict_names_a_hole_only_beyond_the_tolerance():
    assert crosscheck.verdict(1.0, 1.0005) == "collocation no worse"
    assert crosscheck.verdict(1.1, 1.0) == "collocation no worse"
    assert crosscheck.verdict(0.9, 1.0).startswith("shooting better by 0.1000 l")
    assert crosscheck.verdict(None, 1.0) == "shooting found no feasible optimum"


@pytest.fixture(scope="module")
def aircraft_nlp(model, synthetic_database):
    database, _ = synthetic_database
    problem = aircraft.AircraftProblem.from_aircraft(model, "conventional", 0.1, V0_bounds=(1.5, 1.5))
    ip = aircraft.interpolants_for(database, problem)
    settings = aircraft_shooting.AircraftShootingSettings(n_steps=200)
    return problem, ip, aircraft_shooting.AircraftClimbShooting(model, problem, ip, 1.5, settings)


STATES = [
    [1.5, 0.0, 0.2, 0.1, 0.0, 0.0, 1.0, 1.0, 1.0],
    [1.0, 0.6, 0.5, 0.75, 0.3, 0.2, 0.9, 0.95, 1.0],
    [0.4, 1.2, -0.3, 1.5, 0.5, 0.6, 0.2, 0.3, 0.8],
]


@pytest.mark.parametrize("k", range(len(STATES)))
def test_aircraft_shooting_rhs_is_the_collocations(aircraft_nlp, model, k):
    """At a few states, the shooting's right-hand side (its own control mapping: T/W and δe from
    the PCHIP, the rest fixed) equals the collocation phase's (state layout with the elevator
    row, controls T/W and δė) exactly, and the independent NumPy EOM (linear tables, not the NLP's
    B-splines) within a few per cent, as the elevator-authority test measures for the same lookups."""
    import casadi as ca

    problem, ip, nlp = aircraft_nlp
    x, thrust, elevator = np.array(STATES[k]), 0.05 + 0.02 * k, np.radians(-10.0 + 8.0 * k)
    T_s, e_s = ca.SX.sym("T"), ca.SX.sym("e")
    ours = np.array(nlp.rhs(x, ca.Function("u", [T_s, e_s], [nlp.controls(ca, T_s, e_s)])(thrust, elevator)))
    Z = ca.DM(np.append(x, elevator))
    W = ca.DM([thrust, 0.3])  # an elevator rate: it does not enter the conventional EOM
    collocation = np.array(casadi_rhs(model, problem, ip)(x, aircraft.full_controls(ca, problem, Z, W)))
    assert ours.ravel() == pytest.approx(collocation.ravel(), rel=1e-12, abs=1e-12)
    c = perching.PerchControls(
        thrust_to_weight=thrust,
        incidence_rad=problem.fixed.incidence_rad,
        boom_rad=problem.fixed.boom_rad,
        tail_incidence_rad=problem.fixed.tail_incidence_rad,
        elevator_rad=elevator,
    )
    numpy_rhs = perching.perching_rhs(model, problem.stall_model, x, c)
    assert ours.ravel()[[3, 4, 5]] == pytest.approx(numpy_rhs[[3, 4, 5]], rel=1e-12)  # θ̇ = q, ẋ, ḣ
    assert ours.ravel()[[0, 1]] == pytest.approx(numpy_rhs[[0, 1]], rel=0.03, abs=0.01)
    assert ours.ravel()[2] == pytest.approx(numpy_rhs[2], rel=0.08, abs=0.05)


def test_aircraft_shooting_rk4_agrees_with_rk45_and_starts_settled(aircraft_nlp):
    """The optimiser's fixed-step RK4 (200 steps) against scipy's adaptive RK45 with scipy's PCHIP
    (independent of the CasADi one) at random decision vectors; the start is a settled pull-up
    state: γ0 = 0, V0 fixed, the mixing states at p0."""
    problem, _, nlp = aircraft_nlp
    starts, _ = shooting.random_starts(nlp.bounds, (0.8, 1.5), 3, seed=3)
    for z in starts:
        z[aircraft_shooting.Q0] = 0.3
        rk4 = np.array(nlp.roll(z))[:, -1]
        rk45 = nlp.rk45(z, rtol=1e-10)
        assert rk4[:6] == pytest.approx(rk45[:6], abs=2e-6)
        x0 = np.array(nlp.x0(z)).ravel()
        assert x0[:2] == pytest.approx([1.5, 0.0])
        assert x0[6] == pytest.approx(float(fpm.stall.steady_mixing(z[aircraft_shooting.THETA0], problem.stall_model)))


POINT_MASS = pm.ClimbProblem(V0=2.0, Vf=0.3, aero=fpm.point_mass_aero())


def test_point_mass_rk4_outputs_are_rk45s():
    """The stage's point-mass shooting (1000 fixed RK4 steps and the PCHIP in CasADi) against the
    dissertation's (scipy RK45 at rtol 1e-10 on scipy's PCHIP), at random decision vectors: cost,
    final-speed miss, pitch and path heights. Measured: within 8e-9 (tolerance 1e-7)."""
    s = shooting.ShootingSettings(n_nodes=8, rtol=1e-10, n_path=30)
    rk45 = shooting._Shooting(POINT_MASS, s)
    rk4 = shooting._RK4Shooting(POINT_MASS, replace(s, integrator="rk4"))
    rk45.tau_path = rk4.tau_path  # the RK4's path points lie on its grid
    starts, _ = shooting.random_starts(rk45.bounds, (0.5, 2.0), 3, seed=11)
    for z in starts:
        z[1:] = 0.3 * z[1:] + 0.2  # moderate α: runs that reach the final time
        assert rk4.outputs(z) == pytest.approx(rk45.outputs(z), abs=1e-7)


def test_point_mass_search_agrees_with_collocation_from_its_cold_guesses():
    """Glider, V0 = 2, |α| ≤ 60°, V_f = 0.3: two random starts of annealing (5 iterations) + SLSQP
    (8 PCHIP nodes, the stage's RK4, 400 steps) against the collocation from its three cold
    feedback-law guesses (40 intervals). Measured (2026-12-22): shooting 0.6881 l (one start
    feasible; the RK45 integrator gives the same 0.6881 l in 49 s, 6 nodes 0.7238 l), collocation
    0.6893 l (−0.17 %). Since the climb also holds h ≥ 0 at its midpoints (d171226), the
    cold collocation lands in 0.6768 l (−1.6 %): the shooting must be no better, within 3 %.
    The collocation started from the shooting's best must reach
    at most both (measured 0.6606 l: the shooting's basin holds a better collocation optimum than
    the cold guesses found)."""
    settings = shooting.ShootingSettings(
        n_nodes=8, rtol=1e-8, maxiter=100, annealing_maxiter=5, n_path=60, integrator="rk4", n_steps=400
    )
    best, rows = shooting.climb_shooting_search(POINT_MASS, settings, n_starts=2, seed=7)
    transcription = TranscriptionSettings(n_climb=40)
    coll = pm.climb_collocation(POINT_MASS, transcription, SolverSettings(n_starts=3))
    assert [r["start"] for r in rows] == [0, 1]
    assert {"undershoot", "objective", "success", "status", "iterations", "constraint_violation"} <= set(rows[0])
    assert not any("wall" in k for k in rows[0])
    assert best.constraint_violation < shooting.FEASIBLE and coll.success
    assert coll.undershoot * (1 - 1e-3) <= best.undershoot <= coll.undershoot * 1.03
    assert 0.0 < best.undershoot < 0.5 * (POINT_MASS.V0**2 - POINT_MASS.Vf**2)  # below a glider's energy bound
    warm = pm.climb_collocation(POINT_MASS, transcription, SolverSettings(), guess=best)
    assert warm.success
    assert warm.undershoot <= min(best.undershoot, coll.undershoot) + 1e-3


def test_a_collocation_optimum_its_mesh_does_not_resolve_is_no_result():
    """The cross-check's collocation rows are judged like the trajectory stage's optima: a climb
    whose per-interval RK defect exceeds the tolerance (1e-2) is ``mesh_unresolved`` and not
    feasible. Glider, V0 = 2, V_f = 0.1, the three cold starts: on 6 intervals one start "finds"
    0.979 l, below every resolved optimum (1.07 l on 60 intervals), and an independent RK45
    re-simulation of its controls over the whole climb misses its final state by 0.55 (measured):
    every 6-interval optimum is rejected, every 60-interval one kept, and each verdict agrees with
    the whole-climb re-simulation's (miss above / below the tolerance)."""
    from perchpipe.ocp.resimulation import point_mass_system, resimulate

    glider = replace(POINT_MASS, Vf=0.1, alpha_max_rad=np.radians(60.0))
    optima = {}
    for n, kept in ((6, False), (60, True)):
        optima[n] = runs = pm.climb_collocation_starts(
            glider, TranscriptionSettings(n_climb=n), SolverSettings(n_starts=3)
        )
        assert len(runs) == 3 and all(r.success for r in runs)
        for i, r in enumerate(runs):
            row = crosscheck._checked_row(glider, i, "cold", r, 1e-2)
            miss = resimulate(point_mass_system(glider, r)).defect_max
            assert row["feasible"] is kept and (row["status"] == "mesh_unresolved") is not kept, (n, i)
            assert (miss <= 1e-2) is kept, (n, i, miss)
    assert min(r.undershoot for r in optima[6]) < 1.0 < min(r.undershoot for r in optima[60])
    # with the stage's refinement (the mesh doubled from the optimum, up to 96 intervals) the
    # 6-interval artefact becomes a resolved optimum, and its 0.979 l rises above 1 l
    artefact = min(optima[6], key=lambda r: r.undershoot)
    row = crosscheck._checked_row(glider, 2, "cold", artefact, 1e-2, TranscriptionSettings(n_climb=6), 96)
    assert row["feasible"] and row["climb_defect"] <= 1e-2 and row["undershoot"] > 1.0
