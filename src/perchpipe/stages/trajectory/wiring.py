"""The trajectory stage's DAG wiring: warm-start graph, c.g. groups, and each rule's input paths.

The ``results/`` paths of the trajectory rules live here and only here. Standard library only:
Snakemake imports this module when it parses the workflow.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

from perchpipe.stages.trajectory.cases import Case


def nested_predecessors(case: Case, all_cases: Mapping[str, Case]) -> list[str]:
    """Cases whose optimum warm-starts ``case`` (rule trajectory's ``warm_starts`` inputs).

    Nested ones, feasible points of ``case``: same model (point mass, or aircraft, configuration
    and c.g.) and V_f, and
    either the next lower T/W at the same α_max or the next lower α_max at the same T/W of the
    study (the bound only widens), so the undershoot cannot rise with T/W or α_max through a
    local optimum. For a stable or unstable c.g. also the neutral c.g.'s case of the same
    parameters, and for a morphing case the conventional case of the same parameters, mapped
    by :func:`~perchpipe.stages.trajectory.frames.perch_guess_from_frame` (guesses only: neither is
    nested, :func:`~perchpipe.stages.trajectory.solve.start_role`).
    An aircraft case with no start at all otherwise (a second root of the nested graph, e.g.
    the lowest α_max of the α_max sweep) takes its group's first root as a guess (the largest
    α_max, then the lowest T/W), which solves faster and better than its cold path."""
    same = [
        c for c in all_cases.values() if c.kind == case.kind and c.cg == case.cg and c.final_speed == case.final_speed
    ]
    out = _nested_only(case, same)
    if case.kind != "point_mass" and case.cg == "neutral" and not out:
        roots = sorted(
            (c for c in same if not _nested_only(c, same)), key=lambda c: (-c.alpha_max_deg, c.thrust_to_weight)
        )
        if roots and roots[0].name != case.name:
            out.append(roots[0].name)
    if case.kind != "point_mass" and case.cg != "neutral":
        # not nested (another c.g. is another model), but a start of the right shape, and the
        # same one for the stable and unstable c.g., so their comparison depends less on basins
        out += [
            c.name
            for c in all_cases.values()
            if c.kind == case.kind
            and c.cg == "neutral"
            and (c.thrust_to_weight, c.alpha_max_deg, c.final_speed)
            == (case.thrust_to_weight, case.alpha_max_deg, case.final_speed)
        ]
    if case.kind == "morphing":  # not nested, but the conventional optimum is a guess of the right shape
        twin = replace(case, kind="conventional")
        out += [
            c.name
            for c in all_cases.values()
            if c.kind == "conventional"
            and (c.cg, c.thrust_to_weight, c.alpha_max_deg, c.final_speed)
            == (twin.cg, twin.thrust_to_weight, twin.alpha_max_deg, twin.final_speed)
        ]
    return out


def _nested_only(case: Case, same: Sequence[Case]) -> list[str]:
    """The nested predecessors among ``same`` (cases of ``case``'s model and V_f): the next
    lower T/W at the same α_max and the next lower α_max at the same T/W."""
    out = []
    for key, other in (("thrust_to_weight", "alpha_max_deg"), ("alpha_max_deg", "thrust_to_weight")):
        lower = [c for c in same if getattr(c, other) == getattr(case, other) and getattr(c, key) < getattr(case, key)]
        if lower:
            out.append(max(lower, key=lambda c: getattr(c, key)).name)
    return out


#: where rule ``trajectory_round1`` writes the first round of a c.g. group's cases
ROUND1_DIR = "results/trajectories/round1"


def case_output(name: str, stage: str = "final") -> str:
    """The artifact of case ``name``: its final optimum, or (``stage="round1"``) the first round
    of a case of a c.g. group (:func:`cg_group`)."""
    if stage not in ("final", "round1"):
        raise ValueError(f"stage {stage!r} is not 'final' or 'round1'")
    return f"results/trajectories/{name}.parquet" if stage == "final" else f"{ROUND1_DIR}/{name}.parquet"


def cg_group(case: Case, all_cases: Mapping[str, Case]) -> list[str]:
    """The aircraft cases that differ from ``case`` in their c.g. alone (``case`` among them),
    the neutral c.g. first, then by name; [] for a point mass or a c.g. with no siblings.

    These are the cases of the second round (``aircraft.cg_second_round``, :func:`rule_inputs`):
    the c.g. comparison of Figs 3.16 and 3.18 then does not hang on which c.g. starts the chain."""
    if case.kind == "point_mass":
        return []
    key = (case.kind, case.thrust_to_weight, case.alpha_max_deg, case.final_speed)
    group = [c for c in all_cases.values() if (c.kind, c.thrust_to_weight, c.alpha_max_deg, c.final_speed) == key]
    if len(group) < 2:
        return []
    return [c.name for c in sorted(group, key=lambda c: (c.cg != "neutral", c.name))]


def round1_cases(all_cases: Mapping[str, Case], second_round: bool) -> list[str]:
    """The cases with a first round (rule ``trajectory_round1``): every member of a c.g. group,
    if the second round is on."""
    return [name for name, c in all_cases.items() if second_round and cg_group(c, all_cases)]


def rule_inputs(
    case_name: str, all_cases: Mapping[str, Case], *, stage: str = "final", second_round: bool = False
) -> dict[str, Any]:
    """Inputs of rule ``trajectory`` (``stage="final"``) or ``trajectory_round1`` for one case:
    the aero tables, the trim sweep and the calibrated parameters, and, for an aircraft case, its warm starts.

    Without a second round (or outside a c.g. group) the warm starts are the optima of
    :func:`nested_predecessors`. With ``second_round``, a member of a c.g. group
    (:func:`cg_group`) is solved twice:

    * round 1 (``stage="round1"``): from its nested predecessors' final optima, as without the
      round, but the neutral c.g.'s start is its round-1 optimum;
    * round 2 (the final artifact): ``previous`` is its own round-1 optimum, kept unless a start
      does better, and ``warm_starts`` are the group's other optima: for the neutral c.g., the
      other c.g. positions' round-1 optima; for those, the neutral c.g.'s final optimum and
      each other's round-1 optima (a Gauss-Seidel sweep: neutral first, the graph acyclic).
    """
    c = all_cases[case_name]
    group = cg_group(c, all_cases) if second_round else []
    if stage == "round1" and not group:
        raise ValueError(
            f"trajectory case {case_name} has no first round (not in a c.g. group with the second round on)"
        )
    inputs: dict[str, Any] = {
        "wingbody": "results/aero/wingbody.parquet",
        "tail": "results/aero/tail.parquet",
        "trim_sweep": "results/trim/sweep.parquet",
        "calibration": "results/calibration/parameters.parquet",  # the calibrated aircraft (issue 18)
    }
    if group and stage == "final":
        first, others = group[0], group[1:]
        inputs["previous"] = case_output(case_name, "round1")
        inputs["warm_starts"] = (
            [case_output(n, "round1") for n in others]
            if case_name == first
            else [case_output(first)] + [case_output(n, "round1") for n in others if n != case_name]
        )
        return inputs
    previous = nested_predecessors(c, all_cases)
    if previous:
        inputs["warm_starts"] = [case_output(n, "round1" if n in group else "final") for n in previous]
    return inputs
