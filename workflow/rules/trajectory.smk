# Stage: perching trajectory optimisation (Chapter 3, Figs 3.3 and 3.8-3.23).
#
# rule trajectory          results/trajectories/{case}.parquet, one job per case of
#                          perchpipe.stages.trajectory.cases.cases(config["trajectories"]): dive + climb time
#                          histories, solver record in the metadata (a failed case is written too)
# rule trajectory_round1   results/trajectories/round1/{case}.parquet: with
#                          trajectories.aircraft.cg_second_round, the first round of the cases
#                          that differ in their c.g. alone; rule trajectory is then their second
#                          round, from each other's optima (perchpipe.stages.trajectory.rule_inputs)
#                          Both also write results/timings/trajectories/[round1/]{case}.json, the
#                          job's computer times (run-dependent: no rule reads them; bench/run.py does)
# rule trajectory_summary  results/trajectories/summary.parquet: one row per case;
#                          results/trajectories/orderings.parquet: the dissertation's claims checked
# rule figures_trajectory  results/figures/fig_3_*.png

import perchpipe.report.figures.names
import perchpipe.stages.trajectory.cases
import perchpipe.stages.trajectory.wiring

TRAJECTORY_CASES = perchpipe.stages.trajectory.cases.cases(config["trajectories"])
TRAJECTORY_OUTPUTS = expand("results/trajectories/{case}.parquet", case=list(TRAJECTORY_CASES))
TRAJECTORY_SECOND_ROUND = bool(config["trajectories"]["aircraft"]["cg_second_round"])
TRAJECTORY_ROUND1_CASES = perchpipe.stages.trajectory.wiring.round1_cases(TRAJECTORY_CASES, TRAJECTORY_SECOND_ROUND)
TRAJECTORY_FIGURES = perchpipe.report.figures.names.TRAJECTORY_FIGURES
TRAJECTORY_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=TRAJECTORY_FIGURES)
# a case's params: the part of the section its solve depends on (stages.trajectory.cases.case_settings)
CONFIG_USES["trajectory"] = [{"section": "trajectories"}, {"section": "aircraft"}]
CONFIG_USES["trajectory_round1"] = CONFIG_USES["trajectory"]
CONFIG_USES["trajectory_summary"] = [{"section": "trajectories"}]
CONFIG_USES["figures_trajectory"] = []


rule trajectory:
    input:
        unpack(
            lambda wildcards: perchpipe.stages.trajectory.wiring.rule_inputs(
                wildcards.case, TRAJECTORY_CASES, second_round=TRAJECTORY_SECOND_ROUND
            )
        ),
    output:
        "results/trajectories/{case}.parquet",
        timings="results/timings/trajectories/{case}.json",
    log:
        "results/logs/trajectories/{case}.log",
    wildcard_constraints:
        case="|".join(TRAJECTORY_CASES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    params:
        case=lambda wildcards: perchpipe.tools.canonical.canonical(vars(TRAJECTORY_CASES[wildcards.case])),
        # only what this case's solve depends on: adding a case to a sweep reruns that case
        # (and, through their warm-start inputs, its nested successors), not the study
        cfg=lambda wildcards: perchpipe.tools.canonical.canonical(
            perchpipe.stages.trajectory.cases.case_settings(config["trajectories"], TRAJECTORY_CASES[wildcards.case])
        ),
        aircraft=aircraft_slice,
        code=code_hash("trajectory.py"),
    script:
        "../scripts/trajectory.py"


use rule trajectory as trajectory_round1 with:
    input:
        unpack(
            lambda wildcards: perchpipe.stages.trajectory.wiring.rule_inputs(
                wildcards.case, TRAJECTORY_CASES, stage="round1", second_round=TRAJECTORY_SECOND_ROUND
            )
        ),
    output:
        "results/trajectories/round1/{case}.parquet",
        timings="results/timings/trajectories/round1/{case}.json",
    log:
        "results/logs/trajectories/round1/{case}.log",
    wildcard_constraints:
        case="|".join(TRAJECTORY_ROUND1_CASES) or "(?!)",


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
