"""The tail's angle of attack and the wing-body's attached-flow terms (issue 18), each against an
independent reference: Table 3.1, the rigid-body kinematics of the tail point computed from the
airframe's geometry by finite differences, the downwash and Datcom formulas in closed form."""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from perchpipe.aero import stall
from perchpipe.aircraft import airframe
from perchpipe.aircraft.loads import Controls, Separation, loads

PUBLISHED = Path(__file__).resolve().parents[1] / "resources" / "dissertation" / "published.csv"


def _published(row_id: str) -> float:
    with PUBLISHED.open(newline="") as f:
        return float(next(r for r in csv.DictReader(f) if r["id"] == row_id)["published"])


def _no_wake_lag(alpha_tail, alpha, downwash):
    return alpha_tail - (alpha - downwash)


def test_table_3_1_nominal_is_a_level_tail(model):
    """θ_t is measured from the boom: Table 3.1's nominal θ_b = θ_t = −15° is a tail at zero
    incidence to the fuselage, so at q = α̇ = 0 the tail sees α − ε, with no override."""
    nominal = model.aircraft.nominal
    assert nominal["boom_deg"] == _published("table_3_1.boom.nominal") == -15.0
    assert nominal["tail_incidence_deg"] == _published("table_3_1.tail_incidence.nominal") == -15.0
    c = Controls(boom_rad=np.radians(nominal["boom_deg"]), tail_incidence_rad=np.radians(nominal["tail_incidence_deg"]))
    alpha = np.radians([-3.0, 2.0, 9.0])
    ld = loads(model, 12.0, alpha, 0.0, 0.0, c)
    np.testing.assert_allclose(_no_wake_lag(ld.alpha_tail_rad, alpha, ld.downwash_rad), 0.0, atol=1e-15)
    # the incidence to the fuselage is θ_b − θ_t at any boom angle: level when θ_t = θ_b ...
    for boom_deg in (10.0, 45.0, 80.0):
        b = np.radians(boom_deg)
        level = loads(model, 12.0, alpha, 0.0, 0.0, Controls(boom_rad=b, tail_incidence_rad=b))
        np.testing.assert_allclose(_no_wake_lag(level.alpha_tail_rad, alpha, level.downwash_rad), 0.0, atol=1e-15)
        # ... and a leading-edge-down θ_t beyond the boom angle lowers the tail's α one for one
        down = loads(model, 12.0, alpha, 0.0, 0.0, Controls(boom_rad=b, tail_incidence_rad=b + 0.1))
        np.testing.assert_allclose(down.alpha_tail_rad - level.alpha_tail_rad, -0.1, atol=1e-15)


def _tail_flow_angle(model, V, alpha, q, boom, boom_rate, h=1e-6):
    """Direction of the air relative to the tail's quarter chord, from the geometry alone: the
    c.g.'s velocity plus ω × r plus d r/dt of the tail relative to the c.g., the derivative in θ_b
    by central differences of tail_position and mass_properties (not their analytic derivatives)."""
    ac = model.aircraft

    def rel(b):  # tail relative to the c.g. in body axes (x forward, z down)
        x_t, z_t = airframe.tail_position(ac.tail, b)
        mp = model.mass(b)
        return np.array([-(x_t - mp.x_cg_m), -(z_t - mp.z_cg_m)])

    r = rel(boom)
    r_dot = (rel(boom + h) - rel(boom - h)) / (2 * h) * boom_rate
    u, w = V * np.cos(alpha), V * np.sin(alpha)
    # ω = (0, q, 0): ω × r = (q r_z, −q r_x) in (x, z)
    u_t, w_t = u + q * r[1] + r_dot[0], w - q * r[0] + r_dot[1]
    return float(np.arctan2(w_t, u_t))


@pytest.mark.parametrize("boom_deg", [-15.0, 20.0, 45.0, 80.0])
@pytest.mark.parametrize("alpha_deg", [2.0, 25.0])
def test_pitch_rate_and_boom_plunge_terms_follow_the_tail_kinematics(model, boom_deg, alpha_deg):
    """The rate terms of α_t are the first-order change of the tail's flow angle from the body's
    pitch rate and from the boom's own rotation (θ̇_b × boom length, the plunge)."""
    V, alpha, b = 8.0, np.radians(alpha_deg), np.radians(boom_deg)
    sep = Separation(1.0, 1.0, 1.0, stall.StallModel())  # the same blend for every call below
    base = Controls(boom_rad=b, tail_incidence_rad=b)
    still = loads(model, V, alpha, 0.0, 0.0, base, sep).alpha_tail_rad
    for q, boom_rate in ((0.02, 0.0), (0.0, 0.02), (0.015, -0.01)):
        moved = loads(model, V, alpha, q, 0.0, base.with_(boom_rate_radps=boom_rate), sep).alpha_tail_rad
        # the exact flow angle's first-order part: central difference in the rates (O(rate²/V²) off)
        expected = 0.5 * (
            _tail_flow_angle(model, V, alpha, q, b, boom_rate) - _tail_flow_angle(model, V, alpha, -q, b, -boom_rate)
        )
        assert float(moved - still) == pytest.approx(expected, rel=1e-5, abs=1e-12)
    # the plunge at the default study's scale: 20°/s of boom rate at 8 m/s is ~1.9° at a level boom
    plunge = loads(
        model, V, 0.0, 0.0, 0.0, Controls(boom_rad=0.0, tail_incidence_rad=0.0).with_(boom_rate_radps=np.radians(20.0))
    )
    level = loads(model, V, 0.0, 0.0, 0.0, Controls(boom_rad=0.0, tail_incidence_rad=0.0))
    L_b = model.aircraft.tail.boom_length_m
    dz_cg = float(model.mass(0.0).dz_cg_dboom_m)
    assert float(plunge.alpha_tail_rad - level.alpha_tail_rad) == pytest.approx(
        np.radians(20.0) * (L_b + dz_cg) / V, rel=1e-12
    )


def test_downwash_scales_with_the_wing_bodys_attached_share(model):
    """The database's downwash is an attached-flow quantity: in separated flow it is scaled by the
    area-weighted mixing state of centre body and wings (p_wb = f_b p_body + (1 − f_b) p_wing)."""
    sm = stall.StallModel()
    c = Controls()
    alpha = np.radians(12.0)
    attached = loads(model, 10.0, alpha, 0.0, 0.0, c, Separation(1.0, 1.0, 1.0, sm))
    eps = float(attached.downwash_rad)
    assert eps > 0.01  # a real downwash to scale
    # the body's area fraction from the planform, independently of the model's own integral
    w = model.aircraft.wing
    y = np.linspace(0.0, w.span_m / 2, 200001)
    chord = airframe.wing_chord(w, y)
    f_body = np.trapezoid(np.where(y <= w.center_body_semispan_m, chord, 0.0), y) / np.trapezoid(chord, y)
    for pb, pw in ((0.0, 0.0), (0.5, 0.5), (1.0, 0.0), (0.0, 1.0), (0.3, 0.8)):
        ld = loads(model, 10.0, alpha, 0.0, 0.0, c, Separation(pb, pw, 1.0, sm))
        share = f_body * pb + (1 - f_body) * pw
        assert float(ld.downwash_rad) == pytest.approx(share * eps, rel=1e-4, abs=1e-12)
        # and the tail sees it: α_t = α + θ_b − θ_t − p_wb ε at q = α̇ = 0
        assert float(ld.alpha_tail_rad) == pytest.approx(alpha - share * eps, rel=1e-4)


def test_datcom_rotary_increments_fade_with_separation(model):
    """The wing-body's Datcom pitch-rate lift ΔC_Lq = (½ + 2 x_w/c̄) C_Lα,w q̂ is an attached-flow
    term: with the tail removed, ∂C_L/∂q of the blended wing-body is p_wb times its closed form."""
    ac = model.aircraft
    alone = dataclasses.replace(
        model, aircraft=dataclasses.replace(ac, tail=dataclasses.replace(ac.tail, efficiency=0.0))
    )
    sm = stall.StallModel()
    V, alpha, dq = 10.0, np.radians(6.0), 1e-3
    c = Controls()
    x_w = ac.wing.quarter_chord_x_m - float(alone.mass(c.boom_rad).x_cg_m)
    closed_form = (0.5 + 2 * x_w / alone.mac) * alone.wing_lift_slope * alone.mac / (2 * V)
    for p in (1.0, 0.4, 0.0):
        sep = Separation(p, p, 1.0, sm)
        dCL_dq = (
            float(loads(alone, V, alpha, dq, 0.0, c, sep).CL) - float(loads(alone, V, alpha, -dq, 0.0, c, sep).CL)
        ) / (2 * dq)
        assert dCL_dq == pytest.approx(p * closed_form, rel=1e-9, abs=1e-12)
    # attached flow (Chapter 2, no separation argument) is the p = 1 case
    free = (float(loads(alone, V, alpha, dq, 0.0, c).CL) - float(loads(alone, V, alpha, -dq, 0.0, c).CL)) / (2 * dq)
    assert free == pytest.approx(closed_form, rel=1e-9)


def test_parasite_drag_is_added_in_every_flow_state(model):
    """The aircraft file's C_D0 (fuselage, boom, struts) adds to the drag coefficient one for one,
    attached or separated, and leaves the lift alone."""
    ac = model.aircraft
    clean = dataclasses.replace(model, aircraft=dataclasses.replace(ac, parasite_drag_coefficient=0.0))
    dirty = dataclasses.replace(model, aircraft=dataclasses.replace(ac, parasite_drag_coefficient=0.02))
    sm = stall.StallModel()
    alpha = np.radians([0.0, 8.0, 40.0])
    for sep in (None, Separation(0.2, 0.6, 0.9, sm)):
        a, b = (
            loads(clean, 10.0, alpha, 0.0, 0.0, Controls(), sep),
            loads(dirty, 10.0, alpha, 0.0, 0.0, Controls(), sep),
        )
        np.testing.assert_allclose(b.CD - a.CD, 0.02, rtol=1e-12)
        np.testing.assert_allclose(b.CL, a.CL, rtol=1e-12)
