# perchpipe: the workflow reproducing A. M. Wickenheiser's dissertation on morphing-aircraft
# perching. `snakemake -j2` builds every table and figure under results/; `snakemake -n` shows the
# plan; `snakemake --report results/report.html` collects the figures into one HTML report.

from snakemake.utils import min_version, validate

min_version("9.0")


# perchpipe on the path; the config files read strictly (syntax errors and duplicate keys with
# file and line)
include: "workflow/rules/preflight.smk"


configfile: "config/config.yaml"


# Types, ranges and defaults of every key; fails before any job runs, naming the key. Then the
# same schema with strict types and every error at once, and every file the config names.
validate(config, "workflow/schemas/config.schema.yaml")
check_config_strict(config)


report: "workflow/report/workflow.rst"


scattergather:
    aero_wingbody=config["aero"]["wingbody"]["shards"],
    aero_tail=config["aero"]["tail"]["shards"],


include: "workflow/rules/common.smk"


check_config(config)


include: "workflow/rules/wing_study.smk"
include: "workflow/rules/polars.smk"
include: "workflow/rules/aero.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/trim.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/trajectory.smk"
include: "workflow/rules/search_figures.smk"
include: "workflow/rules/crosscheck.smk"
include: "workflow/rules/stall.smk"
include: "workflow/rules/report.smk"


check_aero_config(config)
check_simulation_config(config)


rule all:
    default_target: True
    input:
        WING_STUDY_OUTPUTS,
        WING_FIGURE_OUTPUTS,
        POLAR_OUTPUTS,
        POLAR_FIGURE_OUTPUTS,
        AERO_OUTPUTS,
        AERO_FIGURE_OUTPUTS,
        CALIBRATION_OUTPUTS,
        CALIBRATION_FIGURE_OUTPUTS,
        TRIM_OUTPUTS,
        STABILITY_OUTPUTS,
        STABILITY_FIGURE_OUTPUTS,
        TRIM_FIGURE_OUTPUTS,
        SIMULATION_OUTPUTS,
        SIMULATION_FIGURE_OUTPUTS,
        TRAJECTORY_OUTPUTS,
        TRAJECTORY_SEARCH_TABLES,
        SEARCH_FIGURE_OUTPUTS,
        CROSSCHECK_OUTPUTS,
        CROSSCHECK_SUMMARY,
        "results/trajectories/summary.parquet",
        "results/trajectories/orderings.parquet",
        TRAJECTORY_FIGURE_OUTPUTS,
        STALL_OUTPUTS,
        REPRODUCTION_OUTPUT,
