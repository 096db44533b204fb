"""Longitudinal loads model (spec §2.3, §2.5): moment transfer, rotary damping against Datcom."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from perchpipe.aircraft import airframe as ac_mod
from perchpipe.aircraft import loads as aircraft_loads
from perchpipe.flight import dynamics

BOOM = np.radians(-15.0)


def test_moment_transfer_follows_the_cg(model):
    """Moving the c.g. aft by Δ adds Δ·(L cos α + D sin α) to the nose-up moment (q = 0)."""
    c = aircraft_loads.Controls(boom_rad=BOOM)
    alpha, V = np.radians(4.0), 12.0
    aft = dataclasses.replace(model, body_cg_x_m=model.body_cg_x_m + 0.05)
    shift = float(aft.mass(BOOM).x_cg_m - model.mass(BOOM).x_cg_m)
    a, b = aircraft_loads.loads(model, V, alpha, 0.0, 0.0, c), aircraft_loads.loads(aft, V, alpha, 0.0, 0.0, c)
    expected = shift * (float(a.lift_N) * np.cos(alpha) + float(a.drag_N) * np.sin(alpha))
    assert float(b.moment_cg_Nm - a.moment_cg_Nm) == pytest.approx(expected, rel=1e-9)


def test_loads_scale_with_dynamic_pressure(model):
    c = aircraft_loads.Controls(boom_rad=BOOM, elevator_rad=np.radians(-3.0))
    slow, fast = (aircraft_loads.loads(model, V, np.radians(5.0), 0.0, 0.0, c) for V in (8.0, 16.0))
    assert float(fast.lift_N / slow.lift_N) == pytest.approx(4.0, rel=1e-12)
    assert float(fast.CM) == pytest.approx(float(slow.CM), rel=1e-12)


def _datcom(model, alpha):
    ac = model.aircraft
    c = aircraft_loads.Controls(boom_rad=BOOM)
    mp = model.mass(BOOM)
    x_t, _ = ac_mod.tail_position(ac.tail, BOOM)
    lt = float(x_t - mp.x_cg_m)
    ld = aircraft_loads.loads(model, 10.0, alpha, 0.0, 0.0, c)
    at = np.degrees(float(ld.alpha_tail_rad))
    a_t = float((model.f["tail_CL"](at + 0.5, 0.0) - model.f["tail_CL"](at - 0.5, 0.0)) / np.radians(1.0))
    V_H = ac.tail.efficiency * ac.tail.area_m2 * lt / (model.S * model.mac)
    a_deg = np.degrees(alpha)
    deps = float(
        (
            model.f["wb_downwash_tail_deg"](a_deg + 0.5, 0, 0, -15.0)
            - model.f["wb_downwash_tail_deg"](a_deg - 0.5, 0, 0, -15.0)
        )
        / 1.0
    )
    return c, lt, a_t, V_H, deps


def test_pitch_damping_matches_datcom_tail_volume(model):
    """C_mq against Datcom's −2·1.1·η V_H a_t l_t/c̄ (spec §2.5)."""
    alpha, V = np.radians(3.0), 12.0
    c, lt, a_t, V_H, _ = _datcom(model, alpha)
    dq = 1e-3
    cm = [float(aircraft_loads.loads(model, V, alpha, q, 0.0, c).CM) for q in (-dq, dq)]
    cmq = (cm[1] - cm[0]) / (2 * dq) * 2 * V / model.mac
    datcom = -2.0 * 1.1 * V_H * a_t * lt / model.mac
    assert cmq < 0
    assert cmq == pytest.approx(datcom, rel=0.1)


def test_downwash_lag_matches_datcom(model):
    """C_mα̇ against Datcom's −2 η V_H a_t (l_t/c̄) dε/dα."""
    alpha, V = np.radians(3.0), 12.0
    c, lt, a_t, V_H, deps = _datcom(model, alpha)
    d = 1e-3
    cm = [float(aircraft_loads.loads(model, V, alpha, 0.0, ad, c).CM) for ad in (-d, d)]
    cmad = (cm[1] - cm[0]) / (2 * d) * 2 * V / model.mac
    datcom = -2.0 * V_H * a_t * lt / model.mac * deps
    assert cmad < 0
    assert cmad == pytest.approx(datcom, rel=0.15)


def test_body_rhs_kinematics(model):
    """Gravity-only check: with the air removed (ρ → 0), u̇ = −g sin θ, ẇ = g cos θ."""
    c = aircraft_loads.Controls(boom_rad=BOOM)
    theta = np.radians(20.0)
    vacuum = dataclasses.replace(model, rho_kgpm3=1e-15)
    rates = dynamics.body_rhs(vacuum, dynamics.body_state(10.0, 0.0, 0.0, theta), c)
    g = model.aircraft.gravity_mps2
    assert rates[0] == pytest.approx(-g * np.sin(theta), rel=1e-5)
    assert rates[1] == pytest.approx(g * np.cos(theta), rel=1e-5)
    state = dynamics.body_state(10.0, np.radians(5.0), 0.0, np.radians(5.0))
    rates = dynamics.body_rhs(model, state, c)
    assert rates[4] == pytest.approx(10.0, rel=1e-12) and abs(rates[5]) < 1e-12  # level flight path


def test_separation_blend_limits(model):
    """p = 1 everywhere is the attached model; p = 0 with i_w = 0 makes the wing-body a flat plate."""
    c = aircraft_loads.Controls(boom_rad=BOOM)
    attached = aircraft_loads.loads(model, 10.0, np.radians(8.0), 0.0, 0.0, c)
    same = aircraft_loads.loads(model, 10.0, np.radians(8.0), 0.0, 0.0, c, aircraft_loads.Separation())
    assert float(same.CL) == pytest.approx(float(attached.CL), rel=1e-12)
    assert float(same.CM) == pytest.approx(float(attached.CM), rel=1e-12)
    assert 0.3 < model.body_area_fraction < 0.5  # centre body 0.6 m x 0.5 m of 0.70 m²
    # Wing-body alone at 60°, fully separated: lift and drag of the flat plate (eqs. 10-11).
    # (no tail, and no parasite drag: the flat plate alone)
    alone = dataclasses.replace(
        model,
        aircraft=dataclasses.replace(
            model.aircraft,
            tail=dataclasses.replace(model.aircraft.tail, efficiency=1e-12),
            parasite_drag_coefficient=0.0,
        ),
    )
    a = np.radians(60.0)
    sep = aircraft_loads.loads(alone, 10.0, a, 0.0, 0.0, c, aircraft_loads.Separation(0.0, 0.0, 0.0))
    assert float(sep.CL) == pytest.approx(1.1 * np.sin(2 * a), rel=1e-6)
    assert float(sep.CD) == pytest.approx(0.9 * (1 - np.cos(2 * a)), rel=1e-6)
    # Mixed states sit between the limits (eq. 15 is linear in p).
    half = aircraft_loads.loads(alone, 10.0, a, 0.0, 0.0, c, aircraft_loads.Separation(0.5, 0.5, 0.5))
    full = aircraft_loads.loads(alone, 10.0, a, 0.0, 0.0, c, aircraft_loads.Separation(1.0, 1.0, 1.0))
    assert float(half.CL) == pytest.approx(0.5 * (float(sep.CL) + float(full.CL)), rel=1e-9)
