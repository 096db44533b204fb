"""Point-mass climb-phase optimiser (Section 3.4): physics checks, collocation, shooting, resimulation.

Case: glider (T/W = 0), V0 = 2.0, |α| ≤ 60°, V_f = 0.1, θ_f ∈ [0°, 90°], smooth stall model.
V0 = 1.5 is not used: with this aero (C_L,max ≈ 1.17) the aircraft cannot pull up to a
near-vertical climb from V0 = 1.5 and IPOPT finds no V_f below ≈ 0.35 (see the report).
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from perchpipe.flight import point_mass as fpm
from perchpipe.ocp import point_mass as pm
from perchpipe.ocp import point_mass_search, resimulation, search, shooting
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings

V0 = 2.0
#: the point-mass climb's transcription (60 graded intervals) and solver (one cold start)
CLIMB = TranscriptionSettings(n_climb=60)
ONE_START = SolverSettings()
SMALL_SEARCH = search.SearchSettings(
    starts=16, batches=1, refine=2, hops=2, patience=2, hop_scale=0.15, tolerance=1e-3, seed=3
)


#: the climb searched from eight designed starts (a single cold start's outcome depends on the
#: machine's round-off: the "hold" law converged on one machine and hit 1000 iterations on another)
CLIMB_SEARCH = (
    point_mass_search.PerchSettings(climb_intervals=(30, 60), control_smoothing=1e-3),
    search.SearchSettings(starts=8, batches=1, refine=2, hops=0, patience=1, hop_scale=0.15, tolerance=1e-3, seed=11),
)


def searched(problem):
    """The climb of ``problem`` from its fixed V0 on 60 intervals, ε = 1e-3 (the shooting's)."""
    return point_mass_search.climb_search(problem, *CLIMB_SEARCH)[0]


def resimulate(problem, r):
    return resimulation.resimulate(resimulation.point_mass_system(problem, r))


@pytest.fixture(scope="module", params=["dissertation", "classic"])
def solved(request):
    problem = pm.ClimbProblem(V0=V0, Vf=0.1, aero=fpm.point_mass_aero(request.param))
    return problem, searched(problem)


@pytest.mark.parametrize("alpha_deg", [2.0, 6.0, 25.0])
def test_constant_alpha_glide_converges_to_closed_form(alpha_deg):
    # Equilibrium of V̇ = −C_D V² − sin γ = 0 and γ̇ = C_L V − cos γ / V = 0:
    # tan γ = −C_D/C_L and V² = cos γ / C_L.
    aero = fpm.point_mass_aero()
    alpha = np.radians(alpha_deg)
    cl, cd = aero.coefficients(alpha)
    gamma_eq = -np.arctan(cd / cl)
    V_eq = np.sqrt(np.cos(gamma_eq) / cl)
    assert fpm.steady_glide(alpha, aero) == pytest.approx((V_eq, gamma_eq), rel=1e-12)
    # start trimmed, integrate: the state must stay on the equilibrium
    sol = solve_ivp(
        lambda t, x: fpm.point_mass_rhs(x, (alpha, 0.0), aero),
        (0.0, 30.0),
        [V_eq, gamma_eq, 0.0, 0.0],
        rtol=1e-11,
        atol=1e-13,
    )
    assert sol.y[0, -1] == pytest.approx(V_eq, rel=1e-7)
    assert sol.y[1, -1] == pytest.approx(gamma_eq, abs=1e-7)
    assert sol.y[3, -1] / sol.y[2, -1] == pytest.approx(np.tan(gamma_eq), rel=1e-6)  # straight glide path
    # and a perturbed start (phugoid) decays back to it
    sol = solve_ivp(
        lambda t, x: fpm.point_mass_rhs(x, (alpha, 0.0), aero),
        (0.0, 400.0),
        [1.1 * V_eq, gamma_eq + 0.05, 0.0, 0.0],
        rtol=1e-10,
        atol=1e-12,
    )
    assert sol.y[0, -1] == pytest.approx(V_eq, rel=1e-4)
    assert sol.y[1, -1] == pytest.approx(gamma_eq, abs=1e-4)


def test_collocation_solves_the_glider_climb(solved):
    problem, r = solved
    assert r.success, r.status
    assert r.status == "Solve_Succeeded"
    assert r.constraint_violation < 1e-6
    assert r.iterations > 0 and r.wall_time_s > 0
    V, gamma, x, h = r.states.T
    assert V[0] == pytest.approx(V0) and V[-1] == pytest.approx(0.1, abs=1e-8)
    assert x[-1] == pytest.approx(0.0, abs=1e-12) and h[-1] == pytest.approx(0.0, abs=1e-12)  # perch at the origin
    theta_f = r.controls[-1, 0] + gamma[-1]
    assert -1e-8 <= theta_f <= np.pi / 2 + 1e-8
    assert np.all(np.abs(r.controls[:, 0]) <= problem.alpha_max_rad + 1e-8)
    assert np.min(h) == pytest.approx(h[0], abs=1e-8)  # the start is the lowest point
    # undershoot: positive, O(1), and below the energy bound (V0² − V_f²)/2 for T = 0
    assert 0.5 < r.undershoot < 0.5 * (V0**2 - 0.1**2)
    assert r.undershoot == pytest.approx(-h[0])
    # spec §3.5: finish at maximum drag, landing at α_max
    assert r.controls[-1, 0] == pytest.approx(problem.alpha_max_rad, abs=np.radians(1.0))


def test_resimulation_defect_is_small(solved):
    problem, r = solved
    res = resimulate(problem, r)
    assert res.completed
    assert res.defect.shape == (4,)
    assert res.defect_max == pytest.approx(float(np.max(res.defect)))
    assert res.defect_max < 1e-2  # Hermite–Simpson, 60 graded intervals, adaptive DOP853 re-run


def test_infeasible_case_returns_status_not_exception():
    problem = pm.ClimbProblem(V0=1.5, Vf=0.1, alpha_max_rad=np.radians(1.0), aero=fpm.point_mass_aero())
    r = pm.climb_collocation(problem, CLIMB, SolverSettings(ipopt_options={"ipopt.max_iter": 300}))
    assert not r.success
    assert r.status != "Solve_Succeeded"
    assert r.constraint_violation > 1e-3
    assert r.iterations > 0 and r.wall_time_s > 0


def test_undershoot_falls_with_thrust_and_alpha_max():
    base = pm.ClimbProblem(V0=V0, Vf=0.1, aero=fpm.point_mass_aero())
    J_tw = [searched(replace(base, thrust_max=tw)) for tw in (0.0, 0.25)]
    J_am = [searched(replace(base, alpha_max_rad=np.radians(a))) for a in (30.0, 60.0)]
    for r in J_tw + J_am:
        assert r.success, r.status
    assert J_tw[1].undershoot < J_tw[0].undershoot
    assert J_am[1].undershoot < J_am[0].undershoot


@pytest.mark.parametrize(("flat_plate", "rtol", "fd_step"), [("dissertation", 1e-8, 1e-5), ("classic", 1e-10, 1e-6)])
def test_shooting_agrees_with_collocation(flat_plate, rtol, fd_step):
    """The dissertation's method (direct shooting, PCHIP + SLSQP + RK45) warm-started from the
    collocation optimum (31 nodes sampled from it) must stay near it.
    On the classic plate the forward-difference gradients need RK45 at rtol 1e-10 with steps of
    1e-6: at rtol 1e-8 and steps of 1e-5 their noise (rtol/step ~ 1e-3) stalled SLSQP 0.33 % above the
    optimum. Measured: dissertation plate 1.038230 vs 1.038192 l (+0.004 %, the looser settings
    halve its run time); classic 1.101608 vs 1.101721 l (−0.010 %)."""
    problem = pm.ClimbProblem(V0=V0, Vf=0.1, aero=fpm.point_mass_aero(flat_plate))
    coll = searched(problem)
    shoot = shooting.climb_shooting(
        problem, shooting.ShootingSettings(n_nodes=31, rtol=rtol, fd_step=fd_step, maxiter=100), guess=coll
    )
    assert shoot.constraint_violation < 1e-5
    assert resimulate(problem, shoot).defect_max < 1e-4
    # PCHIP on 31 nodes spans fewer histories than 60 collocation intervals: never much below the
    # collocation's optimum, and within 2 % above it. Measured on the searched optima: dissertation
    # plate 1.02547 l collocation, 1.03019 l shooting (+0.46 %); classic 1.06211 l, 1.07668 l
    # (+1.37 %, SLSQP at its 100-iteration cap). The cross-check from the shooting's own random
    # starts is the stage's (perchpipe.stages.crosscheck).
    assert coll.undershoot * (1 - 1e-3) <= shoot.undershoot <= coll.undershoot * 1.02


# --- robust V0 scan and nested warm starts (Section 3.4) -------------------------------------
# Small meshes keep these fast; the default study uses 60 intervals and six start speeds.
def test_vary_start_speed_fig_3_8():
    # spec §3.5, Fig. 3.8: the optimum's open-loop controls from V0 = f V*
    problem = pm.ClimbProblem(V0=2.6, Vf=0.1, thrust_max=0.1, aero=fpm.point_mass_aero())
    r, _ = point_mass_search.climb_search(problem, search_settings=SMALL_SEARCH)  # the short optimum, t_f ≈ 1.5
    assert r.success, r.status
    runs = {run.factor: run for run in resimulation.vary_start_speed(problem, r, (0.9, 1.0, 1.1))}
    star, fast, slow = runs[1.0], runs[1.1], runs[0.9]
    for run in runs.values():
        assert run.states[0] == pytest.approx([run.V0, 0.0, r.states[0, 2], r.states[0, 3]])
        assert run.end == "V=0" or run.t[-1] > r.t_final  # V -> 0 or past t_f to the time cap
    # V* retraces the optimum to the perch (0, 0) at V_f (collocation accuracy)
    assert star.state_at_t_final[[2, 3]] == pytest.approx([0.0, 0.0], abs=2e-2)
    assert star.state_at_t_final[0] == pytest.approx(problem.Vf, abs=2e-2)
    # more speed: above the perch at t_f; less: below it, having stalled (least speed before t_f)
    assert fast.state_at_t_final[3] > 0.05 and slow.state_at_t_final[3] < -0.05
    assert slow.t[slow.i_min_speed] <= r.t_final + 1e-9
    with pytest.raises(ValueError, match="positive"):
        resimulation.vary_start_speed(problem, r, (0.0,))


def _level_trim_thrust(aero, V):
    """Closed form of level, unaccelerated flight at V: T cos α = C_D V², T sin α + C_L V² = 1."""
    from scipy.optimize import brentq

    def lift_excess(alpha):
        cl, cd = aero.coefficients(alpha)
        return cd * V**2 * np.tan(alpha) + cl * V**2 - 1.0

    alpha = brentq(lift_excess, np.radians(-10.0), np.radians(12.0))  # attached flow
    return alpha, aero.coefficients(alpha)[1] * V**2 / np.cos(alpha)


def _energy_check(r):
    """E = h + V²/2 changes by ∫ V (T cos α − C_D V²) dt (the EOM's energy identity), by
    Simpson's rule on each interval's node, midpoint, node."""
    V, gamma, x, h = r.states.T
    alpha, thrust = r.controls.T
    cd = fpm.point_mass_aero().coefficients(alpha)[1]
    power = V * (thrust * np.cos(alpha) - cd * V**2)
    dt = np.diff(r.t[0::2])
    work = float(np.sum(dt / 6 * (power[0:-1:2] + 4 * power[1::2] + power[2::2])))
    return (h[-1] + 0.5 * V[-1] ** 2) - (h[0] + 0.5 * V[0] ** 2), work


def test_point_mass_dive_from_trim_needs_no_altitude_where_it_can_trim_at_the_start_speed():
    """Spec §3.4: "for T/W >= 0.25 the required dive altitude is 0, because the aircraft can
    trim at the required speed". At V0 = 1.8 level flight needs T/W ≈ 0.08 (closed form)."""
    aero = fpm.point_mass_aero()
    _, thrust = _level_trim_thrust(aero, 1.8)
    assert thrust < 0.25
    r = pm.dive_collocation(
        pm.ClimbProblem(V0=1.8, Vf=0.1, aero=aero, thrust_max=0.25),
        np.radians(6.0),
        TranscriptionSettings(n_dive=20),
        ONE_START,
    )
    assert r.success, r.status
    assert r.undershoot < 1e-6  # the dive altitude


@pytest.mark.parametrize("thrust_max", [0.1, 0.05])
def test_point_mass_dive_from_trim_starts_trimmed_and_keeps_the_energy_books(thrust_max):
    """V0 = 3 is above the fastest level flight at T/W = 0.1: the dive starts in level trim no
    faster than that (closed form) and trades altitude for the rest of the speed. T/W = 0.05 is
    below the least thrust of level flight (0.054 at V = 1.5): the start holds up to the
    cruise's thrust, as the cruise start does, and every later node at most 0.05."""
    aero = fpm.point_mass_aero()
    from scipy.optimize import brentq

    problem = pm.ClimbProblem(V0=3.0, Vf=0.1, aero=aero, thrust_max=thrust_max)
    r = pm.dive_collocation(problem, np.radians(6.0), TranscriptionSettings(n_dive=30), ONE_START)
    assert r.success, r.status
    V, gamma, x, h = r.states.T
    assert gamma[0] == pytest.approx(0.0, abs=1e-9)
    if thrust_max == 0.1:
        assert V[0] <= brentq(lambda V: _level_trim_thrust(aero, V)[1] - 0.1, 1.8, 6.0) + 1e-6
    else:
        assert thrust_max < r.controls[0, 1] <= r.extra["cruise_thrust"] + 1e-7
    assert np.all(r.controls[2:, 1] <= thrust_max + 1e-7)  # IPOPT bound tolerance
    rate = fpm.point_mass_rhs(r.states[0], r.controls[0], aero)
    np.testing.assert_allclose(rate[:2], 0.0, atol=1e-9)  # V̇ = γ̇ = 0
    assert V[-1] == pytest.approx(3.0, abs=1e-9) and gamma[-1] == pytest.approx(0.0, abs=1e-9)
    assert r.t_final <= 4.0 + 1e-9
    change, work = _energy_check(r)
    assert change == pytest.approx(work, abs=1e-4)
    # the altitude lost is at least the kinetic energy thrust did not supply
    assert r.undershoot >= 0.5 * (3.0**2 - V[0] ** 2) - work - 1e-4


@pytest.mark.parametrize("thrust_max, start", [(0.0, "trim"), (0.1, "cruise")])
def test_point_mass_dive_from_cruise_starts_on_the_cruise_state(thrust_max, start):
    """A glider has no level trim: it dives from the cruise state, as ``start="cruise"`` does."""
    aero = fpm.point_mass_aero()
    alpha = np.radians(6.0)
    r = pm.dive_collocation(
        pm.ClimbProblem(V0=3.0, Vf=0.1, aero=aero, thrust_max=thrust_max, dive_start=start),
        alpha,
        TranscriptionSettings(n_dive=30),
        ONE_START,
    )
    assert r.success, r.status
    assert r.extra["start"] == "cruise"
    V_cruise, _ = fpm.point_mass_cruise(aero, alpha, thrust_max)
    np.testing.assert_allclose(r.states[0], [V_cruise, 0.0, 0.0, 0.0], atol=1e-9)
    change, work = _energy_check(r)
    assert change == pytest.approx(work, abs=1e-4)
