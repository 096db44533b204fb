# Stage: the reproduction report (every chapter; README "Reproduction report").
#
# rule reproduction  results/reproduction.md: each dissertation table and claim, the published
#                    value, ours (from the Parquet artifacts only), the relative difference and a
#                    verdict; published values the artifacts do not carry come from the shipped
#                    reference tables resources/dissertation/{published,claims}.csv

import perchpipe.stages.reproduction_paths

# Every artifact the report reads (the simulations of the dissertation's maneuvers that the
# config defines) and the reference tables: a change of any of them rebuilds the report.
REPRODUCTION_INPUTS = perchpipe.stages.reproduction_paths.standard_inputs(maneuvers=SIMULATION_CASES)
CONFIG_USES["reproduction"] = []
REPRODUCTION_OUTPUT = perchpipe.stages.reproduction_paths.OUTPUT


rule reproduction:
    input:
        **REPRODUCTION_INPUTS,
    output:
        report(
            REPRODUCTION_OUTPUT,
            caption="../report/reproduction.rst",
            category="Reproduction: dissertation against this run",
        ),
    log:
        "results/logs/reproduction/reproduction.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        code=code_hash("reproduction.py"),
    script:
        "../scripts/reproduction.py"
