# Stage: perching trajectory optimisation (Chapter 3, Figs 3.3 and 3.8-3.23), a global search per case.
#
# rule trajectory_search   results/trajectories/search/{case}/batch{batch}.parquet: one batch of the
#                          case's design of starts (perchpipe.ocp.search), solved on the coarse mesh, its
#                          best refined on the fine mesh; times in results/timings/trajectories/search/
# rule trajectory          results/trajectories/{case}.parquet, the gather: the best of the batches,
#                          basin hopping from it, the finish (mesh refinement, resimulation); dive + climb
#                          time histories, the record (active bounds, the search) in the metadata;
#                          results/trajectories/search/{case}.parquet: every local optimum of the case
# rule trajectory_summary  results/trajectories/summary.parquet: one row per case;
#                          results/trajectories/orderings.parquet: the dissertation's claims checked
# rule figures_trajectory  results/figures/fig_3_*.png

import perchpipe.report.figures.names
import perchpipe.stages.trajectory.cases
import perchpipe.stages.trajectory.wiring

TRAJECTORY_CASES = perchpipe.stages.trajectory.cases.cases(config["trajectories"])
TRAJECTORY_OUTPUTS = expand("results/trajectories/{case}.parquet", case=list(TRAJECTORY_CASES))
TRAJECTORY_SEARCH_TABLES = expand("results/trajectories/search/{case}.parquet", case=list(TRAJECTORY_CASES))
TRAJECTORY_FIGURES = perchpipe.report.figures.names.TRAJECTORY_FIGURES
TRAJECTORY_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=TRAJECTORY_FIGURES)
# a case's params: the part of the section its solve depends on (stages.trajectory.cases.case_settings)
CONFIG_USES["trajectory"] = [{"section": "trajectories"}, {"section": "aircraft"}]
CONFIG_USES["trajectory_search"] = CONFIG_USES["trajectory"]
CONFIG_USES["trajectory_summary"] = [{"section": "trajectories"}]
CONFIG_USES["figures_trajectory"] = []


rule trajectory_search:
    input:
        **perchpipe.stages.trajectory.wiring.COMMON_INPUTS,
    output:
        "results/trajectories/search/{case}/batch{batch}.parquet",
        timings="results/timings/trajectories/search/{case}/batch{batch}.json",
    log:
        "results/logs/trajectories/search/{case}/batch{batch}.log",
    wildcard_constraints:
        case="|".join(TRAJECTORY_CASES),
        batch=r"\d+",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    resources:
        runtime=60,
        mem_mb=2000,
    params:
        case=trajectory_case_params,
        cfg=trajectory_case_cfg,
        aircraft=aircraft_slice,
        code=code_hash("trajectory_search.py"),
    script:
        "../scripts/trajectory_search.py"


rule trajectory:
    input:
        unpack(
            lambda wildcards: perchpipe.stages.trajectory.wiring.gather_inputs(
                wildcards.case, TRAJECTORY_CASES[wildcards.case].kind, config["trajectories"]
            )
        ),
    output:
        "results/trajectories/{case}.parquet",
        table="results/trajectories/search/{case}.parquet",
        timings="results/timings/trajectories/{case}.json",
    log:
        "results/logs/trajectories/{case}.log",
    wildcard_constraints:
        case="|".join(TRAJECTORY_CASES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    resources:
        runtime=60,
        mem_mb=2000,
    params:
        case=trajectory_case_params,
        cfg=trajectory_case_cfg,
        aircraft=aircraft_slice,
        # the batches' computer times, read when present but no input: a rerun batch's new times
        # must not rerun the gather (its artifacts hold no time)
        batch_timings=lambda wildcards: perchpipe.stages.trajectory.wiring.gather_timings(
            wildcards.case, TRAJECTORY_CASES[wildcards.case].kind, config["trajectories"]
        ),
        code=code_hash("trajectory.py"),
    script:
        "../scripts/trajectory.py"


rule trajectory_summary:
    input:
        TRAJECTORY_OUTPUTS,
    output:
        summary=report(
            "results/trajectories/summary.parquet",
            caption="../report/trajectories.rst",
            category="Chapter 3: perching trajectories",
        ),
        orderings=report(
            "results/trajectories/orderings.parquet",
            caption="../report/orderings.rst",
            category="Chapter 3: perching trajectories",
        ),
    log:
        "results/logs/trajectories/summary.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=rule_config("trajectory_summary"),
        code=code_hash("trajectory_summary.py"),
    script:
        "../scripts/trajectory_summary.py"


rule figures_trajectory:
    input:
        summary="results/trajectories/summary.parquet",
        cases=TRAJECTORY_OUTPUTS,
    output:
        report(
            "results/figures/{fig}.png",
            caption="../report/figures_trajectory.rst",
            category="Chapter 3: perching trajectories",
        ),
    log:
        "results/logs/figures/{fig}.log",
    wildcard_constraints:
        fig="|".join(TRAJECTORY_FIGURES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        code=code_hash("figures_trajectory.py"),
    script:
        "../scripts/figures_trajectory.py"
