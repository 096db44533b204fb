"""The global search (perchpipe.ocp.search) on a problem with a known global optimum, and the
point-mass search against independent references: the energy bound, the old three-law multistart,
and the decoupling of the point mass's dive and climb at the lowest point."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pytest
from scipy.optimize import minimize

from perchpipe.flight.point_mass import point_mass_aero
from perchpipe.ocp import point_mass as pm
from perchpipe.ocp import point_mass_search, search
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings
from perchpipe.ocp.solver import WARM_START_IPOPT_OPTIONS


def rastrigin(x: float) -> float:
    """Local minima near every integer, the global one at 0 (value 0)."""
    return float(x**2 - 10.0 * np.cos(2 * np.pi * x) + 10.0)


@dataclass
class Rastrigin:
    """A 1-D adapter: a design point is a start in [-5, 5], a local solve is L-BFGS-B within the
    start's basin (the unit cell around the nearest integer)."""

    dimensions = ("x",)
    calls: int = 0

    def guess(self, u):
        return -5.0 + 10.0 * float(u[0])

    def solve(self, x0, stage):
        self.calls += 1
        cell = float(np.floor(x0 + 0.5))  # a local solve: it stays in its start's basin
        r = minimize(lambda x: rastrigin(x[0]), [x0], method="L-BFGS-B", bounds=[(cell - 0.5, cell + 0.5)])
        x = float(r.x[0])
        return search.Solve(True, "ok", rastrigin(x), 0.0, rastrigin(x), x, 0.0, int(r.nit), 0.0, x)

    def perturb(self, s, rng, scale):
        return float(np.clip(s.solution + 10.0 * scale * rng.standard_normal(), -5.0, 5.0))


SETTINGS = search.SearchSettings(
    starts=16, batches=3, refine=2, hops=30, patience=8, hop_scale=0.15, tolerance=1e-6, seed=1
)


def test_the_design_is_seeded_and_the_batches_split_it():
    a, b = search.design(SETTINGS, 3), search.design(SETTINGS, 3)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (16, 3) and np.all((a >= 0) & (a < 1))
    other = search.design(replace(SETTINGS, seed=2), 3)
    assert not np.allclose(a, other)
    parts = [search.batch_indices(SETTINGS, k) for k in range(SETTINGS.batches)]
    assert sorted(i for p in parts for i in p) == list(range(16))
    # a low-discrepancy design: every half of every axis holds close to half the points
    for j in range(3):
        assert 6 <= np.sum(a[:, j] < 0.5) <= 10
    with pytest.raises(ValueError, match="batch"):
        search.batch_indices(SETTINGS, 3)


def test_the_design_finds_the_global_basin_and_the_table_says_how_often():
    adapter = Rastrigin()
    out = point_mass_search.run_search(adapter, SETTINGS)
    assert out.best.objective == pytest.approx(0.0, abs=1e-8)  # the global minimum
    assert out.record["best_found_by"] >= 1 and out.record["starts"] == 16
    coarse = [r for r in out.rows if r["stage"] == "coarse"]
    assert sorted(r["start"] for r in coarse) == list(range(16))
    reached = [r for r in out.rows if r["reaches_best"]]
    assert reached and all(r["stage"] == "fine" and r["objective"] <= 1e-6 for r in reached)
    assert len(out.times_s) == len(out.rows)


def test_monotonic_basin_hopping_climbs_down_from_a_poor_basin_and_stops_by_its_rule():
    adapter = Rastrigin()
    start = adapter.solve(3.0, "fine")  # the local minimum near x = 3 (f ≈ 9)
    assert start.objective > 8.0
    best, rows, times, improved = search.basin_hop(adapter, SETTINGS, start, 100, 0)
    assert best.objective < 1e-6 and improved >= 1
    # monotone: each kept hop is better than the incumbent it replaced by more than the tolerance
    kept, last = [start.objective], -1
    for i, r in enumerate(rows):
        if r["success"] and r["objective"] < kept[-1] - SETTINGS.tolerance:
            kept.append(r["objective"])
            last = i
    assert kept[-1] == pytest.approx(best.objective) and np.all(np.diff(kept) < 0) and len(kept) == improved + 1
    # the stopping rule: `patience` hops in a row without improvement after the last kept one, or all hops
    assert len(rows) == SETTINGS.hops or len(rows) - 1 - last == SETTINGS.patience
    assert [r["start"] for r in rows] == list(range(100, 100 + len(rows)))
    again = search.basin_hop(Rastrigin(), SETTINGS, start, 100, 0)
    assert [r["objective"] for r in again[1]] == [r["objective"] for r in rows]  # seeded


GLIDER = pm.ClimbProblem(V0=2.0, Vf=0.1, alpha_max_rad=np.radians(60.0), aero=point_mass_aero())
SMALL = search.SearchSettings(
    starts=16, batches=1, refine=3, hops=4, patience=2, hop_scale=0.15, tolerance=1e-3, seed=7
)
PERCH = point_mass_search.PerchSettings(climb_intervals=(20, 40), dive_intervals=(12, 24))


@pytest.fixture(scope="module")
def glider_search():
    return point_mass_search.climb_search(GLIDER, PERCH, SMALL)


def test_climb_search_is_no_worse_than_the_old_multistart_and_within_the_energy_bound(glider_search):
    """Independent references: the three feedback-law starts of ``climb_collocation`` on the same
    mesh and smoothing (the search includes no such start, so it must find that basin or a better
    one by itself), the energy bound of a glider (no climb above (V0² − V_f²)/2) and an RK45
    re-simulation of the optimum's controls."""
    best, outcome = glider_search
    assert best.success
    old = pm.climb_collocation(
        GLIDER, TranscriptionSettings(n_climb=40, control_smoothing=PERCH.control_smoothing), SolverSettings(n_starts=3)
    )
    assert old.success
    assert best.extra["objective"] <= old.extra["objective"] + 1e-6
    assert 0.0 < best.undershoot < 0.5 * (GLIDER.V0**2 - GLIDER.Vf**2)
    from perchpipe.ocp.resimulation import point_mass_system, resimulate

    assert resimulate(point_mass_system(GLIDER, best)).defect_max < 5e-3
    assert outcome.record["best_found_by"] >= 1 or outcome.record["best_source"] == "hop"


def test_the_joint_optimum_is_its_own_climb_and_dive_solved_apart():
    """The point mass's dive and climb share only V0 at the lowest point, so the joint optimum's
    climb is the optimal climb from its V0 and its dive the least dive to that V0: the two NLPs
    solved apart, on the same meshes, from their own guesses, give the same costs."""
    problem = pm.ClimbProblem(V0=2.0, Vf=0.1, alpha_max_rad=np.radians(60.0), thrust_max=0.1, aero=point_mass_aero())
    cruise_alpha = np.radians(4.0)
    adapter = point_mass_search.PointMassSearch(problem, PERCH, joint=True, cruise_alpha_rad=cruise_alpha)
    out = point_mass_search.run_search(adapter, replace(SMALL, hops=2))
    best = out.best
    assert best.success
    V0 = best.start_speed
    fixed = replace(problem, V0=V0)
    # the climb alone from the joint's climb, IPOPT started where it is: it stays (a KKT point of it)
    alone = point_mass_search.PerchNLP(
        fixed,
        PERCH.climb_intervals[1],
        PERCH.dive_intervals[1],
        PERCH,
        joint=False,
        cruise_alpha_rad=cruise_alpha,
        max_iter=200,
        overrides=WARM_START_IPOPT_OPTIONS,
    ).solve({"climb": best.solution["climb"], "V0": V0})
    assert alone.success and alone.undershoot == pytest.approx(best.undershoot, abs=2e-4)
    dive = pm.dive_collocation(
        fixed,
        cruise_alpha,
        TranscriptionSettings(n_dive=PERCH.dive_intervals[1], control_smoothing=1e-4),
        SolverSettings(),
    )
    assert dive.success
    assert dive.undershoot == pytest.approx(best.dive_altitude, abs=2e-3)
    assert "V0_max" not in best.active_bounds and "V0_min" not in best.active_bounds


def test_the_default_climb_search_reaches_the_independent_optimum_of_the_glider_plate():
    """Issue 19's plate (glider, V0 2.5, α_max 60°, V_f 0.1, the dissertation's flat plate): an
    independent solver's optimum is 1.002 l, a trajectory an adaptive RK re-simulation confirms to
    1e-7. ``climb_search`` with its defaults must come within 0.5 % of it (measured 1.0018 l), and
    its optimum must exist: an RK45 re-simulation of its controls ends within 2.5e-3 l of the
    perch's altitude (the undershoot) and within 1e-2 of every final state on the 60-interval mesh
    (measured 2.0e-3 and 5.7e-3)."""
    problem = pm.ClimbProblem(V0=2.5, Vf=0.1, alpha_max_rad=np.radians(60.0), aero=point_mass_aero())
    best, outcome = point_mass_search.climb_search(problem)
    assert best.success and best.undershoot <= 1.002 * 1.005
    assert not set(best.extra["active_bounds"]) & set(point_mass_search.ARTIFICIAL_BOUNDS)
    from perchpipe.ocp.resimulation import point_mass_system, resimulate

    check = resimulate(point_mass_system(problem, best))
    assert check.completed and check.defect[pm.H] < 2.5e-3 and check.defect_max < 1e-2


def test_a_fine_optimum_is_refined_until_every_interval_meets_the_defect_tolerance():
    """A 10-interval climb does not resolve the glider's flare (per-interval RK defect 0.025 against
    a tolerance of 1e-3): :meth:`PointMassSearch.resolve` doubles the climb mesh from the optimum
    until it does (160 intervals), and an independent RK45 re-simulation of the whole climb under
    the result's controls then ends within 2e-3 of its final state (measured 8.9e-4). Capped at 20
    intervals the optimum stays unresolved and is no result."""
    from perchpipe.ocp.resimulation import point_mass_system, resimulate

    settings = point_mass_search.PerchSettings(
        climb_intervals=(10, 10), dive_intervals=(8, 8), defect_tolerance=1e-3, max_climb_intervals=160
    )
    adapter = point_mass_search.PointMassSearch(GLIDER, settings, joint=False, cruise_alpha_rad=0.0)
    raw = adapter.nlp["fine"].solve(adapter.guess(np.full(8, 0.5)))
    assert raw.success and adapter.climb_defect(raw) > 1e-2
    resolved = adapter.resolve(raw)
    assert resolved.success and "mesh_resolution" not in resolved.active_bounds
    assert resolved.solution["climb_intervals"] == 160 and resolved.solution["climb_defect"] <= 1e-3
    climb = point_mass_search.to_result(GLIDER, resolved)
    assert climb.t.size == 2 * 160 + 1
    check = resimulate(point_mass_system(replace(GLIDER, V0=resolved.start_speed), climb))
    assert check.completed and check.defect_max < 2e-3
    capped = point_mass_search.PointMassSearch(
        GLIDER, replace(settings, max_climb_intervals=20), joint=False, cruise_alpha_rad=0.0
    ).resolve(raw)
    assert not capped.success and capped.status == "mesh_unresolved"
    assert "mesh_resolution" in capped.active_bounds and capped.solution["climb_defect"] > 1e-3
