"""What the trajectory stage measures on an optimum besides its cost: the elevator authority along an
aircraft perch (Fig. 3.23) and the point-mass climb flown from other start speeds (Fig. 3.8)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from perchpipe.aircraft.loads import AircraftModel
from perchpipe.ocp import aircraft, point_mass
from perchpipe.ocp.resimulation import vary_start_speed


def elevator_authority(
    model: AircraftModel,
    problem: aircraft.AircraftProblem,
    interpolants: Mapping[str, Any],
    r: aircraft.AircraftTrajectory,
) -> dict[str, np.ndarray]:
    """ΔC_M available from full up and full down elevator along a trajectory (Fig. 3.23): the
    pitching moment at each sample with δe at its limits minus the moment with the trajectory's
    own δe, every other state and control unchanged. ``interpolants`` must keep the tail's δe
    axis (``interpolants_for(..., free_elevator=True)``)."""
    import casadi as ca

    from perchpipe.flight.perching import casadi_rhs

    f = casadi_rhs(model, problem.stall_model, interpolants, with_coefficients=True)
    lo, hi = np.radians(model.aircraft.limits["elevator_deg"])
    n = r.states.shape[0]
    u = np.array(aircraft.full_controls(ca, problem, ca.DM(r.states.T), ca.DM(r.controls.T)))
    fm = f.map(n)

    def cm(elev):
        uu = u.copy()
        if elev is not None:
            uu[4, :] = elev
        return np.array(fm(r.states[:, :9].T, uu)[1])[2]

    nominal = cm(None)
    return {"CM": nominal, "dCM_up": cm(lo) - nominal, "dCM_down": cm(hi) - nominal}


#: Start-speed factors of Fig. 3.8 (V0 / V*, V* the optimum's start speed).
FIG_3_8_FACTORS = (0.9, 1.0, 1.1)


def start_speed_family(
    problem: point_mass.ClimbProblem, climb: point_mass.TrajectoryResult, factors: tuple[float, ...] = FIG_3_8_FACTORS
) -> list[dict[str, Any]]:
    """Fig. 3.8 data: the climb optimum's open-loop controls flown from V0 = factor · V*
    (:func:`perchpipe.ocp.resimulation.vary_start_speed`), as JSON-ready records for the case metadata:
    factor, V0, end, i_min_speed and the histories t, V, x, h (perch frame, nondimensional)."""
    return [
        {
            "factor": r.factor,
            "V0": r.V0,
            "end": r.end,
            "i_min_speed": r.i_min_speed,
            **{k: r.states[:, i].tolist() for i, k in ((0, "V"), (2, "x"), (3, "h"))},
            "t": r.t.tolist(),
        }
        for r in vary_start_speed(problem, climb, factors)
    ]
