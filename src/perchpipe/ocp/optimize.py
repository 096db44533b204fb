"""Former home of the point-mass optimiser: its names, re-exported from where they now live.

Kept so that cited names resolve; new code imports from :mod:`perchpipe.flight.point_mass`
(aerodynamics, EOM), :mod:`perchpipe.ocp.point_mass` (climb and dive), :mod:`perchpipe.ocp.point_mass_scan`
(the V0 scan), :mod:`perchpipe.ocp.shooting`, :mod:`perchpipe.ocp.resimulation` and
:mod:`perchpipe.ocp.transcription`.
"""

from perchpipe.flight.point_mass import (
    PointMassAero,
    fit_point_mass_aero,
    point_mass_aero,
    point_mass_cruise,
    point_mass_rhs,
    steady_glide,
)
from perchpipe.ocp.point_mass import T_FINAL_MAX, ClimbProblem, TrajectoryResult, climb_collocation, dive_collocation
from perchpipe.ocp.point_mass_scan import SCAN_COLUMNS, ClimbScan, climb_best, climb_nested, undershoot_vs_start_speed
from perchpipe.ocp.resimulation import OpenLoopRun, Resimulation, resimulate, vary_start_speed
from perchpipe.ocp.shooting import climb_shooting
from perchpipe.ocp.solver import SOLVED, SolverRecord, solve_opti
from perchpipe.ocp.transcription import graded_mesh

__all__ = [
    "SCAN_COLUMNS",
    "SOLVED",
    "T_FINAL_MAX",
    "ClimbProblem",
    "ClimbScan",
    "OpenLoopRun",
    "PointMassAero",
    "Resimulation",
    "SolverRecord",
    "TrajectoryResult",
    "climb_best",
    "climb_collocation",
    "climb_nested",
    "climb_shooting",
    "dive_collocation",
    "fit_point_mass_aero",
    "graded_mesh",
    "point_mass_aero",
    "point_mass_cruise",
    "point_mass_rhs",
    "resimulate",
    "solve_opti",
    "steady_glide",
    "undershoot_vs_start_speed",
    "vary_start_speed",
]
