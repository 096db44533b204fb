# Stage: the dissertation's own global method (simulated annealing then SQP on direct shooting, from
# its own seeded random starts) against the collocation, on the same climb problem (issue 19's check).
#
# rule trajectory_crosscheck  results/trajectories/crosscheck/{case}.parquet, one job per point-mass
#                             case and per case of trajectories.crosscheck.aircraft_cases (the
#                             conventional aircraft): the per-start rows of both methods, both bests,
#                             the case's own undershoot and a verdict in the metadata;
#                             results/timings/crosscheck/{case}.json the job's computer times (no rule
#                             reads them; bench-style code does)
# rule crosscheck_summary     results/trajectories/crosscheck/summary.parquet: one row per case
#
# Config: trajectories.crosscheck {enabled, starts, seed, nodes, annealing_maxiter, aircraft_cases};
# each job gets only {crosscheck: {starts, seed, nodes, annealing_maxiter}}, so adding a case reruns that
# case alone.

import perchpipe.stages.trajectory.cases

CROSSCHECK = config["trajectories"].get("crosscheck", {"enabled": False})
CROSSCHECK_KEYS = ("starts", "seed", "nodes", "annealing_maxiter")
CONFIG_USES["trajectory_crosscheck"] = [
    {"section": "trajectories", "keys": ("crosscheck",)},
    {"section": "aircraft"},
]
CONFIG_USES["crosscheck_summary"] = [{"section": "trajectories", "keys": ("crosscheck",)}]


CROSSCHECK_CASES = crosscheck_cases(config)
CROSSCHECK_OUTPUTS = expand("results/trajectories/crosscheck/{case}.parquet", case=CROSSCHECK_CASES)
CROSSCHECK_SUMMARY = ["results/trajectories/crosscheck/summary.parquet"] if CROSSCHECK_CASES else []


rule trajectory_crosscheck:
    input:
        unpack(crosscheck_inputs),
    output:
        "results/trajectories/crosscheck/{case}.parquet",
        timings="results/timings/crosscheck/{case}.json",
    log:
        "results/logs/trajectories/crosscheck/{case}.log",
    wildcard_constraints:
        case="|".join(CROSSCHECK_CASES) or "(?!)",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    params:
        cfg=perchpipe.tools.canonical.canonical(
            {"crosscheck": {k: CROSSCHECK[k] for k in CROSSCHECK_KEYS if k in CROSSCHECK}}
        ),
        aircraft=crosscheck_aircraft,
        code=code_hash("crosscheck.py"),
    script:
        "../scripts/crosscheck.py"


rule crosscheck_summary:
    input:
        CROSSCHECK_OUTPUTS,
    output:
        "results/trajectories/crosscheck/summary.parquet",
    log:
        "results/logs/trajectories/crosscheck/summary.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=perchpipe.tools.canonical.canonical(
            {"crosscheck": {k: CROSSCHECK[k] for k in CROSSCHECK_KEYS if k in CROSSCHECK}}
        ),
        code=code_hash("crosscheck.py"),
    script:
        "../scripts/crosscheck.py"
