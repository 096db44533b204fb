"""The loads and the EOM are written once: the NumPy and the CasADi backends agree to round-off.

The same functions (:func:`perchpipe.aircraft.loads.aero_state`,
:func:`perchpipe.flight.perching.perching_terms`, :func:`perchpipe.flight.dynamics.body_rhs`) run
on NumPy arrays with the GridFunction lookups and on CasADi symbols with CasADi's 'linear'
interpolants, then evaluated numerically. Both lookups are multilinear on the same grid (continued
linearly beyond it), and the expressions are the same, so the two differ only in how each backend
evaluates them (CasADi's graph, NumPy's arrays): the comparison is to round-off, 1e-12 of each
output's largest magnitude over the sample.
"""

from __future__ import annotations

import numpy as np
import pytest

from perchpipe.aero import stall
from perchpipe.aero.database import CasadiLookup, casadi_interpolants
from perchpipe.aircraft.loads import Controls, Separation, aero_state, loads
from perchpipe.backend import CASADI
from perchpipe.flight import dynamics, perching

ca = pytest.importorskip("casadi")
RTOL = 1e-12


def _close(got, expected):
    got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
    scale = np.max(np.abs(expected), axis=0, keepdims=True)
    assert np.all(np.abs(got - expected) <= RTOL * scale), np.max(np.abs(got - expected) / scale)


@pytest.fixture(scope="module")
def lookup(synthetic_database):
    database, _ = synthetic_database
    return CasadiLookup(casadi_interpolants(database, "linear"))


def _random_points(rng, n):
    """(V m/s, α, q, α̇, i_w, θ_b, θ_t, δe, p_body, p_wing, p_tail) inside the synthetic grid."""
    return np.column_stack(
        [
            rng.uniform(6.0, 20.0, n),
            rng.uniform(np.radians(-4.0), np.radians(40.0), n),
            rng.uniform(-1.0, 1.0, n),
            rng.uniform(-2.0, 2.0, n),
            rng.uniform(np.radians(-14.0), np.radians(-1.0), n),
            rng.uniform(np.radians(-14.0), np.radians(44.0), n),
            rng.uniform(-0.2, 0.2, n),
            rng.uniform(-0.3, 0.3, n),
            rng.uniform(0.0, 1.0, (n, 3)),
        ]
    )


@pytest.mark.parametrize("separated", [False, True], ids=["attached", "separated"])
def test_loads_agree_on_numpy_and_casadi(model, lookup, separated):
    """One loads function: lift, drag, moment, C_L, C_D, C_M, α_t and ε on both backends, attached
    and blended flow."""
    sm = stall.StallModel()
    s = ca.MX.sym("s", 11)
    c = Controls(incidence_rad=s[4], boom_rad=s[5], tail_incidence_rad=s[6], elevator_rad=s[7])
    sep = Separation(s[8], s[9], s[10], sm) if separated else None
    state = aero_state(model, s[0], s[1], s[2], c, sep, CASADI, lookup)
    f = ca.Function("loads", [s], [ca.vertcat(*state.at(s[3]), state.downwash_rad)])
    points = _random_points(np.random.default_rng(11), 60)
    got = np.array(f.map(points.shape[0])(points.T)).T
    expected = []
    for p in points:
        c_np = Controls(incidence_rad=p[4], boom_rad=p[5], tail_incidence_rad=p[6], elevator_rad=p[7])
        ld = loads(model, p[0], p[1], p[2], p[3], c_np, Separation(*p[8:], sm) if separated else None)
        expected.append(
            [ld.lift_N, ld.drag_N, ld.moment_cg_Nm, ld.CL, ld.CD, ld.CM, ld.alpha_tail_rad, ld.downwash_rad]
        )
    _close(got, np.array(expected))


@pytest.mark.parametrize("p0_form", ["atan", "smooth"])
def test_perching_eom_agrees_on_numpy_and_casadi(model, lookup, p0_form):
    """One Chapter 3 EOM: :func:`perching.casadi_rhs` (both outputs) against :func:`perching.perching_terms`."""
    sm = stall.StallModel(p0_form=p0_form)
    f = perching.casadi_rhs(model, sm, lookup.f, with_coefficients=True)
    rng = np.random.default_rng(12)
    for _ in range(20):
        x = [*rng.uniform([0.6, -0.5, -1, -0.3, -1, -1], [1.6, 0.8, 1, 1.2, 1, 1]), *rng.uniform(0, 1, 3)]
        u = [*rng.uniform([0, -0.25, -0.25, -0.3, -0.3], [0.3, 0.0, 0.75, 0.3, 0.3]), *rng.uniform(-0.3, 0.3, 3)]
        xdot, coefficients = perching.perching_terms(model, sm, x, perching.PerchControls(*u))
        got_xdot, got_coefficients = (np.array(v).ravel() for v in f(x, u))
        _close(got_xdot[None], np.asarray(xdot)[None])
        _close(got_coefficients[None], np.array(coefficients, dtype=float)[None])


def test_body_eom_agrees_on_numpy_and_casadi(model, lookup):
    """One Chapter 2 EOM: :func:`dynamics.body_rhs` on both backends."""
    x, u = ca.MX.sym("x", 6), ca.MX.sym("u", 7)
    c = Controls(*(u[i] for i in range(7)))
    f = ca.Function("body_rhs", [x, u], [dynamics.body_rhs(model, x, c, CASADI, lookup)])
    rng = np.random.default_rng(13)
    for _ in range(20):
        V, alpha = rng.uniform(6.0, 20.0), rng.uniform(-0.05, 0.25)
        state = dynamics.body_state(V, alpha, rng.uniform(-1, 1), rng.uniform(-0.5, 0.5), 1.0, 2.0)
        controls = [*rng.uniform([-0.3, -0.1, -0.24, -0.24, -0.2, 0.0], [0.3, 0.1, -0.02, 0.7, 0.2, 3.0]), 0.4]
        expected = dynamics.body_rhs(model, state, Controls(*controls))
        _close(np.array(f(state, controls)).ravel()[None], expected[None])
