"""Figure names needed when the workflow is parsed: standard library only.

``workflow/rules/trajectory.smk`` and ``stall.smk`` expand ``results/figures/{name}.png`` over
:data:`TRAJECTORY_FIGURES` and :data:`STALL_FIGURES` in an environment that may hold Snakemake
alone (``snakemake --lint``), so this module imports nothing of the scientific stack.
"""

from __future__ import annotations

__all__ = ["STALL_FIGURES", "TRAJECTORY_FIGURES"]

#: Names of the Chapter 3 figures (results/figures/{name}.png), Figs 3.3 and 3.8-3.23, in the
#: order of :data:`perchpipe.report.figures.ch3.TRAJECTORY_RENDERERS`.
TRAJECTORY_FIGURES: list[str] = [
    "fig_3_3_conventional_alpha_max",
    "fig_3_8_point_mass_start_speed",
    "fig_3_9_point_mass_alpha_max",
    "fig_3_10_point_mass_alpha_max_histories",
    "fig_3_11_point_mass_thrust",
    "fig_3_12_point_mass_thrust_histories",
    "fig_3_13_point_mass_full",
    "fig_3_14_conventional_thrust",
    "fig_3_15_conventional_full",
    "fig_3_16_conventional_cg",
    "fig_3_17_conventional_cg_histories",
    "fig_3_18_morphing_cg",
    "fig_3_19_morphing_climb_histories",
    "fig_3_20_morphing_full",
    "fig_3_21_morphing_dive_histories",
    "fig_3_22_fixed_vs_morphing",
    "fig_3_23_elevator_authority",
]
#: Names of the figures of the separated-flow model (results/figures/{name}.png), Figs 3.5-3.7, all
#: drawn by rule stall_figures (workflow/rules/stall.smk, perchpipe.stages.stall_figures).
STALL_FIGURES: list[str] = ["fig_3_5_mixing", "fig_3_6_static_stall", "fig_3_7_hysteresis"]
