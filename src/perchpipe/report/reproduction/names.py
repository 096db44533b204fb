"""Input keys of the reproduction report, needed when the workflow is parsed: standard library only.

``workflow/rules/report.smk`` builds the report's inputs from these (through
:func:`perchpipe.stages.reproduction_paths.standard_inputs`) in an environment that may hold
Snakemake alone (``snakemake --lint``), so this module imports nothing of the scientific stack.
"""

from __future__ import annotations

__all__ = ["ARTIFACT_KINDS", "MANEUVERS", "REFERENCES", "SIMULATION_PREFIX"]

#: Input key -> artifact kind its file must carry (``simulation_*``: simulation).
ARTIFACT_KINDS: dict[str, str] = {
    "table_1_1": "wing_study/table_1_1",
    "wing_sweep": "wing_study/sweep",
    "distributions": "wing_study/distributions",
    "cp_shift": "wing_study/cp_shift",
    "wingbody": "aero/wingbody",
    "tail": "aero/tail",
    "trim_sweep": "trim/sweep",
    "trim_maneuvers": "trim/maneuvers",
    "eigenvalues": "stability/eigenvalues",
    "plants": "stability/plants",
    "calibration_parameters": "calibration/parameters",
    "calibration_targets": "calibration/targets",
    "summary": "trajectories/summary",
    "orderings": "trajectories/orderings",
}
#: Input key -> path of the shipped reference tables.
REFERENCES: dict[str, str] = {
    "published": "resources/dissertation/published.csv",
    "claims": "resources/dissertation/claims.csv",
}
#: Prefix of the (optional) simulation inputs: ``simulation_<maneuver>``.
SIMULATION_PREFIX = "simulation_"
#: The dissertation's two maneuvers (Figs 2.11-2.16), by their names in ``trim.maneuvers``.
MANEUVERS: tuple[str, str] = ("perch_initiation", "pitch_up")
