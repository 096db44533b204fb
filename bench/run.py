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

import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "tests"))

from perchpipe import geometry, liftingline  # noqa: E402
from vortex_lattice import solve_lattice  # noqa: E402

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
    print(f"AeroSandbox VLM (40x4 panels, rect AR 6, 30°): {t * 1e3:.1f} ms, CL {cl_asb:.4f}; "
          f"ours {t_ours * 1e3:.2f} ms, CL {liftingline.solve(wing, ALPHA).CL:.4f}; ratio {t / t_ours:.0f}x")


if __name__ == "__main__":
    bench_lifting_line()
