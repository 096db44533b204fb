"""Post-stall and dynamic-stall model (spec §3.2, eqs. 10–15)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from perchpipe.aero import stall
from perchpipe.backend import CASADI

MODEL = stall.StallModel()


def test_flat_plate_fits():
    a = np.radians([0.0, 30.0, 45.0, 90.0])
    cl, cd, cm = stall.separated_coefficients(a, MODEL)
    np.testing.assert_allclose(cl, 1.1 * np.sin(2 * a), atol=1e-15)
    np.testing.assert_allclose(cd, 0.9 * (1 - np.cos(2 * a)), atol=1e-15)
    assert cd[-1] == pytest.approx(1.8) and cl[-1] == pytest.approx(0.0, abs=1e-15)
    # c.p. 0.04095|α| + 0.0857 aft of c/4: at 90° C_N = C_D = 1.8
    assert cm[-1] == pytest.approx(-(0.04095 * np.pi / 2 + 0.0857) * 1.8)
    classic = stall.StallModel(flat_plate="classic")
    cl_c, cd_c, _ = stall.separated_coefficients(a, classic)
    # classic flat plate: normal force 2 sin α, resolved into lift and drag
    np.testing.assert_allclose(np.hypot(cl_c, cd_c), 2 * np.sin(a), atol=1e-14)


def test_steady_mixing_function_values():
    """Spec §3.2: p0(4°) = 0.983, p0(16°) = 0.5, p0(37°) ≈ 0, p0(14°) = 0.82, p0(20°) = 0.09."""
    p = stall.steady_mixing(np.radians([0.0, 4.0, 14.0, 16.0, 20.0, 37.0, 60.0]), MODEL)
    np.testing.assert_allclose(p, [1.0, 0.983, 0.82, 0.5, 0.09, 0.0, 0.0], atol=6e-3)
    cont = stall.steady_mixing(np.radians([4.0, 37.0]), stall.StallModel(p0_form="continuous"))
    np.testing.assert_allclose(cont, [1.0, 0.0], atol=1e-12)
    smooth = stall.steady_mixing(np.radians([0.0, 16.0, 37.0]), stall.StallModel(p0_form="smooth"))
    np.testing.assert_allclose(smooth, [1.0, 0.5, 0.0], atol=1e-4)
    assert np.all(np.diff(stall.steady_mixing(np.radians(np.linspace(0, 40, 81)), MODEL)) <= 0)


def test_mixing_state_settles_to_p0():
    chord, V = 0.4, 10.0
    for a_deg in (10.0, 16.0, 25.0):
        a = np.radians(a_deg)
        sol = solve_ivp(
            lambda t, p: stall.mixing_rate(p, a, 0.0, V, chord, MODEL), (0.0, 5.0), [1.0], rtol=1e-10, atol=1e-12
        )
        assert sol.y[0, -1] == pytest.approx(float(stall.steady_mixing(a, MODEL)), abs=1e-8)


def test_ramp_delays_separation_and_reattachment():
    """Pitch up through stall and back: lift overshoots on the way up and lags on the way down (Fig 3.7)."""
    chord, V, rate = 0.4, 10.0, np.radians(60.0)  # 60°/s ramps, reduced rate ~0.02
    a_max = np.radians(35.0)
    t_turn = a_max / rate

    def alpha(t):
        return rate * t if t < t_turn else a_max - rate * (t - t_turn)

    def adot(t):
        return rate if t < t_turn else -rate

    sol = solve_ivp(
        lambda t, p: stall.mixing_rate(p, alpha(t), adot(t), V, chord, MODEL),
        (0.0, 2 * t_turn),
        [1.0],
        dense_output=True,
        max_step=1e-3,
        rtol=1e-9,
        atol=1e-12,
    )
    probe = np.radians(20.0)
    t_up, t_down = probe / rate, t_turn + (a_max - probe) / rate
    p_up, p_down = sol.sol(t_up)[0], sol.sol(t_down)[0]
    p_steady = float(stall.steady_mixing(probe, MODEL))
    assert p_up > p_steady > p_down  # separation delayed going up, reattachment delayed coming down

    def cl(p, a):
        attached = 2 * np.pi * 0.9 * a
        return stall.blend(attached, stall.separated_coefficients(a, MODEL)[0], p)

    assert cl(p_up, probe) > cl(p_steady, probe) > cl(p_down, probe)  # the hysteresis loop of C_L


def test_casadi_backend_matches_numpy():
    import casadi as ca

    x = ca.SX.sym("a")
    for model in (MODEL, stall.StallModel(p0_form="smooth"), stall.StallModel(flat_plate="classic")):
        f = ca.Function(
            "f",
            [x],
            [stall.steady_mixing(x, model, CASADI), *stall.separated_coefficients(x, model, CASADI)],
        )
        for a in np.radians([-30.0, 2.0, 15.0, 50.0]):
            got = [float(v) for v in f(a)]
            want = [float(stall.steady_mixing(a, model)), *(float(v) for v in stall.separated_coefficients(a, model))]
            np.testing.assert_allclose(got, want, atol=1e-12)


def test_bad_model_parameters():
    with pytest.raises(ValueError, match="flat_plate"):
        stall.StallModel(flat_plate="curved")
    with pytest.raises(ValueError, match="alpha_attached"):
        stall.StallModel(alpha_attached_deg=20.0)
