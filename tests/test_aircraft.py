"""ARES-C definition: validation, geometry, morphing kinematics and mass properties."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from perchpipe import aircraft

ARES = Path(__file__).resolve().parents[1] / "config" / "aircraft" / "ares_c.yaml"


@pytest.fixture(scope="module")
def ares():
    return aircraft.load_aircraft(ARES)


def test_stand_in_matches_spec(ares):
    """Spec §2.1 stand-in: m = 4.08 kg, b = 2 m, S ≈ 0.70 m², c̄ ≈ 0.40 m, I_y ≈ 0.37 kg m²."""
    wing = aircraft.wing_planform(ares.wing)
    assert ares.weight_N == pytest.approx(40.0, rel=1e-3)
    assert wing.span == 2.0
    assert wing.area == pytest.approx(0.70, rel=0.02)
    assert wing.mean_aerodynamic_chord == pytest.approx(0.40, rel=0.05)
    tail = aircraft.tail_planform(ares.tail)
    assert tail.area == pytest.approx(ares.tail.area_m2, rel=1e-9)
    props = aircraft.mass_properties(ares, np.radians(ares.nominal["boom_deg"]), body_cg_x_m=0.15)
    assert float(props.Iy_kgm2) == pytest.approx(0.37, rel=0.1)


def test_chord_is_continuous(ares):
    y = np.linspace(0.0, 1.0, 20001)
    c = aircraft.wing_chord(ares.wing, y)
    assert np.max(np.abs(np.diff(c))) < 1e-3
    assert c[0] == ares.wing.center_body_chord_m and c[-1] == pytest.approx(ares.wing.tip_chord_m)


def test_tail_position_follows_boom(ares):
    x, z = aircraft.tail_position(ares.tail, np.radians([0.0, 45.0, -15.0]))
    length = ares.tail.boom_length_m
    assert x[0] == pytest.approx(ares.tail.hinge_x_m + length)
    assert z[1] < 0.0 < z[2]  # boom down positive
    np.testing.assert_allclose(np.hypot(x - ares.tail.hinge_x_m, z - ares.tail.hinge_z_m), length)


def test_mass_property_derivatives_match_finite_differences(ares):
    boom = np.radians(np.linspace(-15.0, 90.0, 8))
    h = 1e-6
    p = aircraft.mass_properties(ares, boom, 0.2)
    plus, minus = aircraft.mass_properties(ares, boom + h, 0.2), aircraft.mass_properties(ares, boom - h, 0.2)
    np.testing.assert_allclose(p.dIy_dboom_kgm2, (plus.Iy_kgm2 - minus.Iy_kgm2) / (2 * h), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(p.dx_cg_dboom_m, (plus.x_cg_m - minus.x_cg_m) / (2 * h), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(p.dz_cg_dboom_m, (plus.z_cg_m - minus.z_cg_m) / (2 * h), rtol=1e-6, atol=1e-9)


def test_parallel_axis_inertia_independent_reference(ares):
    """Point masses summed directly about the c.g. (no shared formula with the module)."""
    b = np.radians(30.0)
    t, m = ares.tail, ares.mass
    body = ares.mass_kg - m.tail_mass_kg - m.boom_mass_kg
    pts = [(body, 0.2, m.body_cg_z_m)]
    # Boom as 2000 point masses along its length (tends to the rod's inertia).
    s = (np.arange(2000) + 0.5) / 2000 * t.boom_length_m
    pts += [(m.boom_mass_kg / 2000, t.hinge_x_m + si * np.cos(b), t.hinge_z_m - si * np.sin(b)) for si in s]
    pts.append((m.tail_mass_kg, t.hinge_x_m + t.boom_length_m * np.cos(b), t.hinge_z_m - t.boom_length_m * np.sin(b)))
    mass = np.array([p[0] for p in pts]); x = np.array([p[1] for p in pts]); z = np.array([p[2] for p in pts])
    xc, zc = np.sum(mass * x) / mass.sum(), np.sum(mass * z) / mass.sum()
    iy = m.body_iy_kgm2 + np.sum(mass * ((x - xc) ** 2 + (z - zc) ** 2))
    props = aircraft.mass_properties(ares, b, 0.2)
    assert float(props.x_cg_m) == pytest.approx(xc, rel=1e-12)
    assert float(props.Iy_kgm2) == pytest.approx(iy, rel=1e-6)


def test_bad_definitions_name_the_key():
    data = yaml.safe_load(ARES.read_text())
    bad = {**data, "wing": {**data["wing"], "tip_chord_m": -0.1}}
    with pytest.raises(aircraft.AircraftError, match="wing.tip_chord_m"):
        aircraft.aircraft_from_mapping(bad)
    missing = {k: v for k, v in data.items() if k != "tail"}
    with pytest.raises(aircraft.AircraftError, match="missing key 'tail'"):
        aircraft.aircraft_from_mapping(missing)
    flap = {**data, "wing": {**data["wing"], "flaperon": {"inner_y_m": 0.9, "outer_y_m": 0.5}}}
    with pytest.raises(aircraft.AircraftError, match="flaperon"):
        aircraft.aircraft_from_mapping(flap)
