"""perchpipe benchmarks: ``make bench`` (or ``python bench/run.py``).

Prints medians of repeated runs and ratios against baselines timed in the
same process. Not a test: nothing here asserts a speed.

Lifting line (issue 2): build + LU-factor per planform and cost per extra
right-hand side at m = M = 101, with the C_L error against a converged
(m = M = 401) solve; baseline: the tests' horseshoe vortex lattice at 200
and 800 spanwise panels (its error against its own 3200-panel solution), and
AeroSandbox's VortexLatticeMethod when installed.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

# One core means one BLAS thread too: set before numpy is imported.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "tests"))

from vortex_lattice import solve_lattice  # noqa: E402

from perchpipe.aero import geometry, liftingline  # noqa: E402

ALPHA = np.radians(3.0)


def median_time(func, repeat: int = 7, number: int = 1) -> float:
    """Median over ``repeat`` runs of the mean time of ``number`` calls, seconds."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            func()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def bench_lifting_line() -> None:
    print("== lifting line (m = M = 101) ==")
    wings = {
        "elliptic AR 10": geometry.elliptic(2.0, 10.0),
        "rectangular AR 6, 30° sweep": geometry.rectangular(2.0, 6.0, 30.0),
        "gull a = 0.2 (constant span)": geometry.gull(0.2),
    }
    header = (
        f"{'wing':30s} {'build+LU':>9s} {'per RHS':>9s} {'CL err':>8s} | "
        f"{'VLM n':>5s} {'VLM err':>8s} {'VLM time':>9s} {'VLM/ours':>8s}"
    )
    print(header)
    for label, wing in wings.items():
        t_build = median_time(lambda: liftingline.build(wing), repeat=9, number=20)
        system = liftingline.build(wing)
        alphas = np.linspace(-0.1, 0.2, 2000)
        t_rhs = median_time(lambda: system.solve(alphas), repeat=7) / alphas.size
        err = abs(system.solve(ALPHA).CL / liftingline.solve(wing, ALPHA, m=401, M=401).CL - 1.0)
        # Baseline: the tests' lattice; its error is against its own n = 3200 solution.
        lattice_ref = solve_lattice(wing.semispan, wing.x_qc, wing.c, ALPHA, n=3200).CL
        for n in (200, 800):
            lattice_err = abs(solve_lattice(wing.semispan, wing.x_qc, wing.c, ALPHA, n=n).CL / lattice_ref - 1.0)
            t_lattice = median_time(lambda: solve_lattice(wing.semispan, wing.x_qc, wing.c, ALPHA, n=n), repeat=5)
            print(
                f"{label:30s} {t_build * 1e3:7.3f}ms {t_rhs * 1e6:7.2f}µs {err:8.1e} | "
                f"{n:5d} {lattice_err:8.1e} {t_lattice * 1e3:7.2f}ms {t_lattice / (t_build + t_rhs):7.0f}x"
            )
    print("targets: build+LU <= 2 ms per planform, <= 20 µs per extra right-hand side (batched)")
    try:
        import aerosandbox as asb  # noqa: F401
    except ImportError:
        print("AeroSandbox not installed: its VortexLatticeMethod baseline is skipped")
    else:
        bench_aerosandbox()


def bench_aerosandbox() -> None:
    import aerosandbox as asb

    wing = geometry.rectangular(2.0, 6.0, 30.0)
    chord = 2.0 / 6.0
    dx = np.tan(np.radians(30.0))
    asb_wing = asb.Wing(
        symmetric=True,
        xsecs=[
            asb.WingXSec(xyz_le=[0, 0, 0], chord=chord, airfoil=asb.Airfoil("naca0001")),
            asb.WingXSec(xyz_le=[dx, 1.0, 0], chord=chord, airfoil=asb.Airfoil("naca0001")),
        ],
    )
    airplane = asb.Airplane(wings=[asb_wing], s_ref=wing.area, c_ref=chord, b_ref=2.0)
    op = asb.OperatingPoint(velocity=10.0, alpha=3.0)

    def run_vlm():
        return asb.VortexLatticeMethod(airplane, op, spanwise_resolution=40, chordwise_resolution=4).run()

    t = median_time(run_vlm, repeat=3)
    t_ours = median_time(lambda: liftingline.solve(wing, ALPHA), repeat=9, number=10)
    cl_asb = run_vlm()["CL"]
    print(
        f"AeroSandbox VLM (40x4 panels, rect AR 6, 30°): {t * 1e3:.1f} ms, CL {cl_asb:.4f}; "
        f"ours {t_ours * 1e3:.2f} ms, CL {liftingline.solve(wing, ALPHA).CL:.4f}; ratio {t / t_ours:.0f}x"
    )


# --- aero database (issue 3) ----------------------------------------------------------


def _aero_inputs():
    import yaml

    from perchpipe.aero.polars import PolarTable
    from perchpipe.tools.io import read_parquet

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    aircraft_def = yaml.safe_load((ROOT / cfg["aircraft"]).read_text())
    polar_dir = ROOT / "results" / "polars"
    if not all((polar_dir / f"{k}.parquet").exists() for k in cfg["airfoils"]):
        raise SystemExit("aero benchmark: run `snakemake -j2 results/polars` first (polars are an input)")
    polars = {k: PolarTable.from_frame(read_parquet(polar_dir / f"{k}.parquet")[0], k) for k in cfg["airfoils"]}
    return cfg, aircraft_def, polars


def bench_aero() -> None:
    from perchpipe.aero import tables as aerotable
    from perchpipe.aircraft import airframe as ac

    print("\n== aero database (default config, one process = one core) ==")
    cfg, aircraft_def, polars = _aero_inputs()
    aero = cfg["aero"]
    wing, tail = ac.wing_from_mapping(aircraft_def["wing"]), ac.tail_from_mapping(aircraft_def["tail"])
    totals = {}
    for component, compute in (("wingbody", aerotable.compute_wingbody), ("tail", aerotable.compute_tail)):
        t_setup = median_time(lambda: aerotable.setup(component, wing, tail, polars, aero), repeat=3)
        s = aerotable.setup(component, wing, tail, polars, aero)
        t_solve = median_time(lambda: compute(s, aero), repeat=3)
        rows = len(compute(s, aero))
        totals[component] = (t_setup + t_solve, rows)
        print(
            f"{component:9s}: setup (factor + loft polars) {t_setup:6.2f} s, solve {t_solve:6.2f} s, "
            f"{rows} rows, {1e6 * t_solve / rows:7.1f} µs/row"
        )
    t_all = sum(t for t, _ in totals.values())
    rows_all = sum(r for _, r in totals.values())
    print(f"default database: {rows_all} rows in {t_all:.2f} s on one core (target <= 30 s)")

    print("growth (wing-body rows = α × i_w × δa × θ_b; α and i_w refined):")
    s = aerotable.setup("wingbody", wing, tail, polars, aero)
    for target in (1e3, 1e4, 1e5, 1e6):
        grid = dict(aero["wingbody"])
        n_alpha = max(2, int(round((target / (7 * 9 * 7)) ** 0.5 * 3)))
        n_inc = max(2, int(round(target / (n_alpha * 9 * 7))))
        grid["alpha_deg"] = {"start": -5.0, "stop": 15.0, "step": 20.0 / (n_alpha - 1)}
        grid["incidence_deg"] = {"start": -15.0, "stop": 0.0, "step": 15.0 / (n_inc - 1)}
        cfg_n = {**aero, "wingbody": grid}
        t0 = time.perf_counter()
        rows = len(aerotable.compute_wingbody(s, cfg_n))
        dt = time.perf_counter() - t0
        print(f"  {rows:8d} rows: {dt:7.2f} s ({1e6 * dt / rows:6.1f} µs/row); -j2 estimate {dt / 2:7.1f} s")


# --- maneuver simulation (spec §2.3, §2.6) ---------------------------------------------


def bench_simulation() -> None:
    """One 40 s simulation of each maneuver (default config): wall time, nfev, where time goes.

    Needs results/aero/*.parquet and results/trim/maneuvers.parquet (`snakemake -j2`). The
    baseline is one right-hand side: nfev × (one body_rhs) is the share of the integrator's
    time the equations of motion take; the rest is solve_ivp's own work and the events.
    """
    import yaml

    from perchpipe.aircraft import airframe as ac
    from perchpipe.aircraft.loads import AircraftModel
    from perchpipe.flight import command, simulate
    from perchpipe.flight.dynamics import body_rhs
    from perchpipe.stages.aero import read_database
    from perchpipe.tools.io import read_parquet

    print("\n== maneuver simulation (default config, one core) ==")
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    sim = cfg["simulation"]
    paths = [
        ROOT / "results" / "aero" / "wingbody.parquet",
        ROOT / "results" / "aero" / "tail.parquet",
        ROOT / "results" / "trim" / "maneuvers.parquet",
    ]
    if not all(p.exists() for p in paths):
        raise SystemExit("simulation benchmark: run `snakemake -j2 results/trim/maneuvers.parquet` first")
    frame, meta = read_parquet(paths[2])
    aircraft_def = yaml.safe_load((ROOT / cfg["aircraft"]).read_text())
    model = AircraftModel.build(
        ac.aircraft_from_mapping(aircraft_def),
        read_database(*paths[:2]),
        body_cg_x_m=meta["extra"].get("body_cg_x_m"),
    )
    for name in frame["maneuver"].unique():
        seq = frame[frame["maneuver"] == name]
        sched = command.schedule_from_trim(
            seq, sim["t_start_s"], sim["t_end_s"], interpolation=sim.get("interpolation", "linear")
        )
        x0 = command.trim_initial_state(seq)
        y, c = x0.copy(), sched(0.5 * (sim["t_start_s"] + sim["t_end_s"]))
        t_rhs = median_time(lambda: body_rhs(model, y, c), repeat=7, number=200)
        for method in ("RK45", "DOP853"):
            results = []

            def one():
                results.append(
                    simulate.simulate(
                        model,
                        sched,
                        x0,
                        sim["t_final_s"],
                        method=method,
                        rtol=sim["rtol"],
                        atol=sim["atol"],
                        output_step_s=sim["output_step_s"],
                    )
                )

            wall = median_time(one, repeat=3)
            r = results[-1]
            integ = statistics.median(x.integration_time_s for x in results)
            print(
                f"{name:17s} {method:6s}: {wall:5.2f} s wall (target <= 5 s), {r.status}, nfev {r.nfev:5d}; "
                f"solve_ivp {integ:5.2f} s of which EOM {r.nfev * t_rhs:5.2f} s "
                f"({r.nfev * t_rhs / integ:4.0%}; body_rhs {1e3 * t_rhs:.2f} ms), recording {r.t_s.size} samples "
                f"{wall - integ:5.2f} s"
            )


# --- linear stability (spec §2.5, Eq. 17) ----------------------------------------------


def bench_stability() -> None:
    """Eq. 17 plant + eigenvalues at every trim point of both trim artifacts (default config).

    Needs results/aero/*.parquet and results/trim/*.parquet (`snakemake -j2`). Baseline: the
    same plants as numerical Jacobians of the nonlinear EOM (8 body_rhs calls per point), which
    the stage also computes as a stored check.
    """
    import numpy as np
    import yaml

    from perchpipe.aircraft import airframe as ac
    from perchpipe.aircraft.loads import AircraftModel
    from perchpipe.flight import stability
    from perchpipe.stages.aero import read_database
    from perchpipe.tools.io import read_parquet

    print("\n== linear stability (default config, one core) ==")
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    paths = [
        ROOT / "results" / "aero" / "wingbody.parquet",
        ROOT / "results" / "aero" / "tail.parquet",
        ROOT / "results" / "trim" / "sweep.parquet",
        ROOT / "results" / "trim" / "maneuvers.parquet",
    ]
    if not all(p.exists() for p in paths):
        raise SystemExit("stability benchmark: run `snakemake -j2 results/trim/sweep.parquet` first")
    aircraft_def = yaml.safe_load((ROOT / cfg["aircraft"]).read_text())
    model = AircraftModel.build(ac.aircraft_from_mapping(aircraft_def), read_database(*map(str, paths[:2])))
    frame = stability.trim_frame(read_parquet(paths[2])[0], read_parquet(paths[3])[0])
    rows = [r for r in frame.to_dict("records") if r["status"] == stability.TRIMMED]
    st = cfg.get("stability", {})
    kw = {
        "step_deg": st.get("fd_step_deg", stability.DEFAULT_STEP_DEG),
        "speed_step": st.get("fd_speed_step", stability.DEFAULT_SPEED_STEP),
    }
    t_plain = median_time(lambda: stability.analyse(model, frame, check_eom=False, **kw), repeat=5)
    t_full = median_time(lambda: stability.analyse(model, frame, check_eom=True, **kw), repeat=3)
    t_plant = median_time(lambda: [stability.plant(model, r, **kw) for r in rows], repeat=5)
    t_jac = median_time(lambda: [stability.eom_jacobian(model, r) for r in rows], repeat=3)
    t_eig = median_time(
        lambda: [stability.modes(np.eye(4) * -1.0 + np.diag([0.5, 0.0, 0.0], 1)) for _ in rows], repeat=5
    )
    n = len(frame)
    print(
        f"{n} trim points ({len(rows)} trimmed): stage {t_plain:5.2f} s without the EOM check, {t_full:5.2f} s with it "
        f"(target <= 5 s); per point {1e3 * t_plain / n:5.2f} ms"
    )
    print(
        f"(2.17) plants {1e3 * t_plant / len(rows):5.2f} ms/point vs EOM-Jacobian baseline "
        f"{1e3 * t_jac / len(rows):5.2f} ms/point "
        f"(ratio {t_jac / t_plant:4.1f}x); eigen-decomposition + labels {1e3 * t_eig / len(rows):5.3f} ms/point"
    )


# --- trim (spec §2.4) -------------------------------------------------------------------


def bench_trim() -> None:
    """Default trim sweep and maneuver trims: wall time (target <= 1 s for the sweep)."""
    import yaml

    from perchpipe.aircraft import airframe as ac
    from perchpipe.aircraft.loads import AircraftModel
    from perchpipe.flight import trim
    from perchpipe.stages.aero import read_database
    from perchpipe.stages.trim import settings as trim_settings

    print("\n== trim (default config, one core) ==")
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    aircraft_def = yaml.safe_load((ROOT / cfg["aircraft"]).read_text())
    paths = [str(ROOT / "results" / "aero" / f"{c}.parquet") for c in ("wingbody", "tail")]
    model = AircraftModel.build(ac.aircraft_from_mapping(aircraft_def), read_database(*paths))
    ts = trim_settings(cfg["trim"])
    t_sweep = median_time(lambda: trim.sweep(model, ts.sweep_alpha_deg, ts.sweep_flaperon_deg), repeat=5)
    n_sweep = len(trim.sweep(model, ts.sweep_alpha_deg, ts.sweep_flaperon_deg))
    t_man = median_time(lambda: trim.maneuvers(model, ts.maneuvers, ts.maneuver_steps), repeat=5)
    print(
        f"sweep: {n_sweep} points in {t_sweep:5.3f} s ({1e3 * t_sweep / n_sweep:4.2f} ms/point, target <= 1 s); "
        f"maneuvers: {2 * cfg['trim']['maneuver_steps']} points in {t_man:5.3f} s"
    )


# --- trajectory optimisation (spec §3.4) ----------------------------------------------------


def bench_trajectories() -> None:
    """Per-class wall times of the default study (results/trajectories/summary.parquet and the
    jobs' timing files results/timings/trajectories/[round1/]<case>.json),
    point-mass collocation against the dissertation's shooting in this process, and the cost
    of one EOM Hessian per lookup variant (targets: point mass <= 5 s, morphing <= 60 s)."""
    import casadi as ca
    import pandas as pd
    import yaml

    from perchpipe.aero.database import casadi_interpolants
    from perchpipe.aircraft import airframe as ac
    from perchpipe.aircraft.loads import AircraftModel
    from perchpipe.flight import perching
    from perchpipe.flight.point_mass import point_mass_aero
    from perchpipe.ocp import aircraft, aircraft_phases, point_mass, shooting
    from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings
    from perchpipe.stages.aero import read_database

    print("\n== trajectory optimisation ==")
    summary = ROOT / "results" / "trajectories" / "summary.parquet"
    if summary.exists():
        import json

        s = pd.read_parquet(summary)
        timings = ROOT / "results" / "timings" / "trajectories"

        def job_s(path: Path) -> float:
            return float(json.loads(path.read_text())["case_wall_time_s"]) if path.is_file() else float("nan")

        job = s["name"].map(lambda n: job_s(timings / f"{n}.json"))
        # a c.g. case of the second round (trajectories.aircraft.cg_second_round) had a round-1 job too
        first = s["name"].map(lambda n: job_s(timings / "round1" / f"{n}.json")).fillna(0.0)
        s = s.assign(case_wall_time_s=job, both_rounds_s=job + first)
        for kind, g in s.groupby("kind"):
            print(
                f"{kind:13s} {len(g):2d} cases: job median {g['case_wall_time_s'].median():6.1f} s, max "
                f"{g['case_wall_time_s'].max():6.1f} s; per case, both rounds: median "
                f"{g['both_rounds_s'].median():6.1f} s, "
                f"max {g['both_rounds_s'].max():6.1f} s; climbs solved {int(g['success'].sum())}/{len(g)}, "
                f"dives solved {int(g['dive_success'].sum())}/{len(g)}"
            )
        print(
            f"all cases: {s['both_rounds_s'].sum() / 60:5.1f} min of job time, i.e. >= "
            f"{s['both_rounds_s'].sum() / 120:5.1f} min with -j2"
        )
    problem = point_mass.ClimbProblem(V0=2.0, Vf=0.1, aero=point_mass_aero("classic"))
    pm_settings = (TranscriptionSettings(n_climb=60), SolverSettings())
    t_col = median_time(lambda: point_mass.climb_collocation(problem, *pm_settings), repeat=3)
    col = point_mass.climb_collocation(problem, *pm_settings)
    start = time.perf_counter()
    # the settings of tests/test_optimize.py::test_shooting_agrees_with_collocation
    sh = shooting.climb_shooting(
        problem, shooting.ShootingSettings(n_nodes=31, rtol=1e-10, fd_step=1e-6, maxiter=100), guess=col
    )
    t_sh = time.perf_counter() - start
    print(
        f"point-mass glider climb (classic plate): collocation {t_col:5.2f} s (J = {col.undershoot:.5f}), "
        f"shooting {t_sh:5.1f} s (J = {sh.undershoot:.5f}, gap {100 * (sh.undershoot / col.undershoot - 1):+.2f} %, "
        f"{t_sh / t_col:4.0f}x slower)"
    )
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    paths = [str(ROOT / "results" / "aero" / f"{c}.parquet") for c in ("wingbody", "tail")]
    if not all(Path(p).exists() for p in paths):
        raise SystemExit("trajectory benchmark: run `snakemake -j2 results/aero/tail.parquet` first")
    db = read_database(*paths)
    model = AircraftModel.build(ac.aircraft_from_mapping(yaml.safe_load((ROOT / cfg["aircraft"]).read_text())), db)
    conv = aircraft.AircraftProblem.from_aircraft(model, "conventional", 0.1, V0_bounds=(0.3, 3.0))
    x0 = np.array([1.0, 0.3, 0.2, 0.5, 0, 0, 0.9, 0.9, 0.9])
    u0 = np.array([0.1, 0.0, np.radians(-15.0), 0.0, -0.1, 0, 0, 0])
    # the wing-body B-spline of a morphing case (α, i_w, θ_b; padded): the separable fit the
    # lookups use against CasADi's own interpolant("bspline"), which solves the Kronecker system
    from perchpipe.aero import splines as aerotable

    # (the table as the lookups read it: continued beyond its incidence axis, continue_incidence)
    grid_axes, grid_values = db.grid("wb")
    grid_axes = [np.asarray(a, dtype=float) for a in grid_axes]
    flap0 = int(np.flatnonzero(np.isclose(grid_axes[2], 0.0))[0])
    padded_axes, padded = aerotable.pad_linearly(
        [grid_axes[0], grid_axes[1], grid_axes[3]], grid_values[:, :, :, flap0, :]
    )
    t_ours = median_time(lambda: aerotable.tensor_spline_coefficients(padded_axes, padded), repeat=5)
    start = time.perf_counter()
    ca.interpolant("wb", "bspline", [list(a) for a in padded_axes], padded.ravel(order="F"))
    t_casadi = time.perf_counter() - start
    print(
        f"wing-body B-spline fit, {'x'.join(str(a.size) for a in padded_axes)} padded nodes x {padded.shape[0]} "
        f"outputs: separable "
        f"{1e3 * t_ours:6.1f} ms, CasADi interpolant {t_casadi:5.1f} s ({t_casadi / t_ours:6.0f}x)"
    )
    variants = {
        "linear 4-D, clamp + slope (baseline)": casadi_interpolants(db, "linear"),
        "B-spline 3-D (flaperon fixed), padded": casadi_interpolants(db, "bspline", {"flaperon_deg": 0.0}),
        "B-spline 1-D (conventional slice), padded": aircraft.interpolants_for(db, conv),
    }
    base = None
    for label, ip in variants.items():
        f = perching.casadi_rhs(model, conv.stall_model, ip)
        x, u, lam = ca.MX.sym("x", 9), ca.MX.sym("u", 8), ca.MX.sym("l", 9)
        H = ca.Function("H", [x, u, lam], [ca.hessian(ca.dot(lam, f(x, u)), ca.vertcat(x, u))[0]])
        t = median_time(lambda: H(x0, u0, np.ones(9)), repeat=5, number=50)
        base = base or t
        print(f"EOM Lagrangian Hessian, {label:42s} {1e3 * t:6.3f} ms/point ({base / t:4.1f}x vs baseline)")
        # what the NLPs do (perchpipe.ocp.solver: "expand": True): the EOM rewritten as SX, then
        # differentiated in SX (an MX Hessian of a B-spline holds derivative nodes SX cannot take)
        fe = f.expand()
        xs, us, ls = ca.SX.sym("x", 9), ca.SX.sym("u", 8), ca.SX.sym("l", 9)
        He = ca.Function("He", [xs, us, ls], [ca.hessian(ca.dot(ls, fe(xs, us)), ca.vertcat(xs, us))[0]])
        te = median_time(lambda: He(x0, u0, np.ones(9)), repeat=5, number=50)
        print(
            f"EOM Lagrangian Hessian, {label + ', SX-expanded':42s} {1e3 * te:6.3f} ms/point "
            f"({base / te:4.1f}x vs baseline)"
        )
    # one conventional climb (20 intervals) with the NLP graph as MX and SX-expanded, same guess
    cruise = aircraft.cruise_trim(model, conv, np.radians(5.0))
    ip = aircraft.interpolants_for(db, conv)
    for expand in (False, True):
        r = aircraft_phases.climb(
            model, conv, ip, cruise, TranscriptionSettings(n_climb=20), SolverSettings(ipopt_options={"expand": expand})
        )
        per_it = (r.wall_time_s - r.extra["build_time_s"]) / max(r.iterations, 1)
        print(
            f"conventional climb, 20 intervals, expand={expand!s:5s}: {r.wall_time_s:6.1f} s, "
            f"{r.iterations} iterations, "
            f"{1e3 * per_it:6.1f} ms/iteration, J = {r.cost:.4f} ({r.status})"
        )


if __name__ == "__main__":
    bench_lifting_line()
    bench_aero()
    bench_trim()
    bench_simulation()
    bench_stability()
    bench_trajectories()
