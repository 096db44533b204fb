"""Former home of the aircraft optimiser: its names, re-exported from where they now live.

Kept so that cited names resolve; new code imports from :mod:`perchpipe.ocp.aircraft` (the
problem, trim, results), :mod:`perchpipe.ocp.aircraft_phases` (climb, dive), :mod:`perchpipe.ocp.perch`
(perch, joint, lexicographic, refined), :mod:`perchpipe.ocp.mixing`, :mod:`perchpipe.ocp.refinement`,
:mod:`perchpipe.ocp.resimulation` and :mod:`perchpipe.ocp.solver`.
"""

from perchpipe.ocp.aircraft import (
    ACTUATORS,
    CONFIGURATIONS,
    MIXING_ROWS,
    AircraftProblem,
    AircraftTrajectory,
    CruiseState,
    PerchResult,
    cruise_trim,
    full_controls,
    interpolants_for,
    mixing_tau1_hat,
)
from perchpipe.ocp.aircraft_phases import ELEVATOR_TO_TAIL_INCIDENCE, climb, dive, guess_from
from perchpipe.ocp.mixing import MIXING_TRANSCRIPTIONS, exponential_mixing
from perchpipe.ocp.perch import lexicographic_dive, perch, perch_joint, refine_perch
from perchpipe.ocp.refinement import defect_ratio, refine_mesh
from perchpipe.ocp.resimulation import Resimulation, local_defects, resimulate
from perchpipe.ocp.solver import GUESS_IPOPT_OPTIONS, WARM_START_IPOPT_OPTIONS

__all__ = [
    "ACTUATORS",
    "CONFIGURATIONS",
    "ELEVATOR_TO_TAIL_INCIDENCE",
    "GUESS_IPOPT_OPTIONS",
    "MIXING_ROWS",
    "MIXING_TRANSCRIPTIONS",
    "WARM_START_IPOPT_OPTIONS",
    "AircraftProblem",
    "AircraftTrajectory",
    "CruiseState",
    "PerchResult",
    "Resimulation",
    "climb",
    "cruise_trim",
    "defect_ratio",
    "dive",
    "exponential_mixing",
    "full_controls",
    "guess_from",
    "interpolants_for",
    "lexicographic_dive",
    "local_defects",
    "mixing_tau1_hat",
    "perch",
    "perch_joint",
    "refine_mesh",
    "refine_perch",
    "resimulate",
]
