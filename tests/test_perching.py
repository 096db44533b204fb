"""Chapter 3 nondimensional EOM with dynamic stall, against Chapter 2's dimensional EOM and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from perchpipe.aero import stall
from perchpipe.aircraft import loads as aircraft_loads
from perchpipe.flight import dynamics, perching, trim

STALL = stall.StallModel()
BOOM = np.radians(-15.0)


def test_attached_flow_agrees_with_the_dimensional_eom(model):
    """Below 4° every p0 is exactly 1: the two formulations must give the same accelerations."""
    sc = perching.Scales.of(model)
    V, alpha, gamma, q = 12.0, np.radians(2.0), np.radians(-3.0), 0.05
    theta = alpha + gamma
    c = perching.PerchControls(thrust_to_weight=0.08, boom_rad=BOOM, elevator_rad=np.radians(-2.0))
    nd = perching.perching_rhs(model, STALL, [V / sc.speed_mps, gamma, q * sc.time_s, theta, 0, 0, 1, 1, 1], c)
    dim = dynamics.body_rhs(
        model,
        dynamics.body_state(V, alpha, q, theta),
        aircraft_loads.Controls(elevator_rad=c.elevator_rad, boom_rad=BOOM, thrust_N=0.08 * model.aircraft.weight_N),
    )
    u, w = V * np.cos(alpha), V * np.sin(alpha)
    V_dot = (u * dim[0] + w * dim[1]) / V
    alpha_dot = (u * dim[1] - w * dim[0]) / V**2
    gamma_dot = dim[3] - alpha_dot
    # Both solve α̇ from two probes of an (almost) affine dependence, in different variables:
    # they agree to the tail's local nonlinearity, ~1e-7.
    assert nd[0] * sc.speed_mps / sc.time_s == pytest.approx(V_dot, rel=2e-6)
    assert nd[1] / sc.time_s == pytest.approx(gamma_dot, rel=2e-6)
    assert nd[2] / sc.time_s**2 == pytest.approx(dim[2], rel=2e-6)
    assert np.allclose(nd[6:], 0.0, atol=1e-12)


def test_steady_glide_reproduces_the_glide_angle_and_mixing_states(model):
    """Fixed controls, no thrust: the aircraft settles on γ = −atan(C_D/C_L) with p_i = p0(α_i)."""
    tr = trim.trim_points(model, np.radians([6.0]), 0.0, 0.0, BOOM, BOOM).iloc[0]
    c = perching.PerchControls(boom_rad=BOOM, elevator_rad=np.radians(tr.elevator_deg))
    sc = perching.Scales.of(model)
    a = np.radians(6.0)
    p = perching.steady_mixing_states(model, STALL, a, c)
    x0 = [tr.V_mps / sc.speed_mps, 0.0, 0.0, a, 0.0, 0.0, *p]
    sol = solve_ivp(lambda t, x: perching.perching_rhs(model, STALL, x, c), (0, 400), x0, rtol=1e-9, atol=1e-11)
    V, gamma, q, theta = sol.y[:4, -1]
    alpha = theta - gamma
    ld = aircraft_loads.loads(
        model,
        V * sc.speed_mps,
        alpha,
        0.0,
        0.0,
        aircraft_loads.Controls(elevator_rad=c.elevator_rad, boom_rad=BOOM),
        aircraft_loads.Separation(*sol.y[6:, -1], STALL),
    )
    assert abs(q) < 1e-6
    assert gamma == pytest.approx(-np.arctan(float(ld.CD / ld.CL)), abs=1e-5)
    assert V**2 == pytest.approx(np.cos(gamma) / float(ld.CL), rel=1e-4)  # γ̇ = 0: C_L V² = cos γ
    np.testing.assert_allclose(sol.y[6:, -1], perching.steady_mixing_states(model, STALL, alpha, c), atol=1e-6)


def test_energy_bookkeeping_through_stall(model):
    """d(V²/2 + h)/dt = T V cos α − C_D V³ along a pull-up into stall (nondimensional energy)."""
    c = perching.PerchControls(thrust_to_weight=0.1, boom_rad=BOOM, elevator_rad=np.radians(-20.0))
    x0 = [1.2, 0.0, 1.0, np.radians(4.0), 0, 0, 1.0, 1.0, 1.0]  # with a nose-up pitch rate
    sol = solve_ivp(
        lambda t, x: perching.perching_rhs(model, STALL, x, c), (0, 3.0), x0, rtol=1e-10, atol=1e-12, dense_output=True
    )
    t = np.linspace(0, 3.0, 3001)
    X = sol.sol(t)
    sc = perching.Scales.of(model)
    alpha = X[3] - X[1]
    assert alpha.max() > np.radians(20.0)  # the pull-up reaches separated flow
    CD = np.empty_like(t)
    for k in range(t.size):  # a closed-form check on a time grid, not a data table
        ld = aircraft_loads.loads(
            model,
            X[0, k] * sc.speed_mps,
            alpha[k],
            X[2, k] / sc.time_s,
            0.0,
            aircraft_loads.Controls(elevator_rad=c.elevator_rad, boom_rad=BOOM, thrust_N=0.1 * model.aircraft.weight_N),
            aircraft_loads.Separation(*X[6:, k], STALL),
        )
        CD[k] = float(ld.CD)
    power = 0.1 * X[0] * np.cos(alpha) - CD * X[0] ** 3
    energy = 0.5 * X[0] ** 2 + X[5]
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    # α̇ enters C_D through the tail lag; evaluating with α̇ = 0 bounds the mismatch by that term.
    assert np.max(np.abs(energy - energy[0] - work)) < 2e-3 * np.max(np.abs(energy - energy[0]))


@pytest.mark.parametrize("p0_form", ["atan", "smooth"])
def test_symbolic_twin_equals_numpy_rhs(model, synthetic_database, p0_form):
    """The CasADi Function used by collocation gives the same ẋ as the numpy EOM (the same
    function on two backends; the 'linear' CasADi tables and the GridFunctions differ by round-off)."""
    from perchpipe.aero import database as aero_database

    database, _ = synthetic_database
    stall_model = stall.StallModel(p0_form=p0_form)
    f = perching.casadi_rhs(model, stall_model, aero_database.casadi_interpolants(database, "linear"))
    rng = np.random.default_rng(20260101)
    for _ in range(12):
        x = [
            rng.uniform(0.6, 1.6),
            rng.uniform(-0.5, 0.8),
            rng.uniform(-1, 1),
            rng.uniform(-0.3, 1.2),
            0.3,
            -0.2,
            *rng.uniform(0, 1, 3),
        ]
        u = [
            rng.uniform(0, 0.3),
            rng.uniform(-1.57, 1.57),
            rng.uniform(-0.26, 1.57),
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.3, 0.3),
            *rng.uniform(-0.3, 0.3, 3),
        ]
        c = perching.PerchControls(*u)
        expected = perching.perching_rhs(model, stall_model, x, c)
        got = np.array(f(x, u)).ravel()
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-13)


def test_wing_incidence_over_table_3_1_reads_bounded_loads(model):
    """Table 3.1 lets the wings rotate to ±90°, far beyond the database's incidence axis. In a
    steady flow (p_i = p0 of each surface's angle) the loads stay bounded and continuous, and
    once the wings are fully separated (|α + i_w| > 37°, p_wing = 0) their attached share,
    continued linearly beyond the table, no longer enters: without the tail, the wing-body's
    C_L then changes with i_w exactly as the wings' flat plate (the body's share is held at
    the table's end). Before the body/wing split, the body's attached fraction of the whole
    continued table made C_L grow without bound with i_w."""
    from dataclasses import replace

    alpha = np.radians(2.0)

    def steady_CL(m, inc_deg):
        c = perching.PerchControls(boom_rad=BOOM, incidence_rad=np.radians(inc_deg))
        p = perching.steady_mixing_states(m, STALL, alpha, c)
        ld = aircraft_loads.loads(
            m,
            10.0,
            alpha,
            0.0,
            0.0,
            aircraft_loads.Controls(boom_rad=BOOM, incidence_rad=c.incidence_rad),
            aircraft_loads.Separation(*p, STALL),
        )
        return float(ld.CL), p

    sweep = np.array([steady_CL(model, i)[0] for i in np.linspace(-90.0, 90.0, 181)])
    assert np.all(np.abs(sweep) < 1.5)
    assert np.max(np.abs(np.diff(sweep))) < 0.1  # 1° steps: no jump at the table's ends
    no_tail = replace(model, aircraft=replace(model.aircraft, tail=replace(model.aircraft.tail, efficiency=0.0)))
    fw = 1.0 - model.body_area_fraction
    for i1, i2 in ((60.0, 85.0), (-60.0, -85.0), (45.0, 90.0)):
        (cl1, p1), (cl2, p2) = steady_CL(no_tail, i1), steady_CL(no_tail, i2)
        assert p1[1] == p2[1] == 0.0 and p1[0] == p2[0] == 1.0
        plate = [float(stall.separated_coefficients(alpha + np.radians(i), STALL)[0]) for i in (i1, i2)]
        assert cl1 - cl2 == pytest.approx(fw * (plate[0] - plate[1]), rel=1e-9, abs=1e-12)
