"""The aircraft-file keys the calibration may fit, and dotted-key access to the aircraft mapping.

Only parameters the aero database does not depend on may be fitted: the tables
(``results/aero/*.parquet``) are computed from the wing and tail geometry, and a fit that moved
them would describe an aircraft whose tables were never built. Standard library only: the
workflow checks ``calibration.parameters`` with it when it parses the config.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["FITTABLE", "apply", "check_keys", "check_parameters", "get"]

#: Keys that change no aero table, with their unit and the typical range for a 2 m, 40 N airframe
#: (the text the parameters artifact and the schema give). The wing and tail sections feed the
#: lifting lines, except the tail's dynamic-pressure ratio, which only the loads use.
FITTABLE: dict[str, tuple[str, str]] = {
    "parasite_drag_coefficient": ("-", "0.01-0.03 on S (fuselage, boom, struts of a small UAV)"),
    "lift_dependent_drag_factor": ("-", "0-0.05: whole-aircraft Oswald factor 0.55-0.85 at this aspect ratio"),
    "mass.body_iy_kgm2": ("kg m^2", "total r_y = sqrt(I_y/m) 0.25-0.40 m for this airframe"),
    "mass.static_margin": ("mac", "0.03-0.15 of the mac"),
    "tail.efficiency": ("-", "0.8-1.0 (dynamic-pressure ratio eta_t)"),
    "mass.tail_mass_kg": ("kg", "0.1-0.3 (tail surfaces and servos)"),
    "mass.boom_mass_kg": ("kg", "0.05-0.2 (a carbon boom)"),
}


def get(aircraft: Mapping[str, Any], key: str) -> Any:
    """The value of dotted ``key`` ("mass.static_margin") in the aircraft mapping; KeyError naming it."""
    node: Any = aircraft
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise KeyError(f"aircraft file has no key {key!r}")
        node = node[part]
    return node


def apply(aircraft: Mapping[str, Any], values: Mapping[str, float]) -> dict[str, Any]:
    """A deep copy of the aircraft mapping with each dotted key of ``values`` set (keys must exist)."""
    out = copy.deepcopy(dict(aircraft))
    for key, value in values.items():
        get(out, key)  # raises for a key the file does not have
        *parents, leaf = key.split(".")
        node = out
        for part in parents:
            node = node[part]
        node[leaf] = float(value)
    return out


def check_keys(keys: Sequence[str], aircraft: Mapping[str, Any] | None = None) -> list[str]:
    """Problems with the fitted keys, one sentence each naming the key (empty if none).

    A key outside :data:`FITTABLE` is refused (the aero database depends on the wing and tail
    geometry); with ``aircraft``, a key the file does not hold is refused too.
    """
    problems = []
    for key in keys:
        if key not in FITTABLE:
            why = (
                "it changes the aero database (its tables are computed from the wing and tail geometry)"
                if key.split(".")[0] in ("wing", "tail")
                else "it is not an assumed [A] parameter the calibration may fit"
            )
            problems.append(
                f"config calibration.parameters: key {key!r} cannot be fitted: {why}; fittable keys: {sorted(FITTABLE)}"
            )
            continue
        if aircraft is not None:
            try:
                get(aircraft, key)
            except KeyError:
                problems.append(f"config calibration.parameters: key {key!r} is not in the aircraft file")
    if len(set(keys)) != len(keys):
        problems.append(f"config calibration.parameters: a key is listed twice in {list(keys)}")
    return problems


def check_parameters(parameters: Sequence[Mapping[str, Any]], aircraft: Mapping[str, Any]) -> None:
    """``calibration.parameters`` ({key, lower, upper} each) checked before any job runs: fittable keys
    the aircraft file holds (:func:`check_keys`) and lower < upper; ValueError naming every problem."""
    problems = check_keys([str(p["key"]) for p in parameters], aircraft)
    problems += [
        f"config calibration.parameters: {p['key']}: lower ({p['lower']}) must be below upper ({p['upper']})"
        for p in parameters
        if not float(p["lower"]) < float(p["upper"])
    ]
    if problems:
        raise ValueError("\n".join(problems))
