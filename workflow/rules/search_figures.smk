# Stage: the spread of each trajectory case's local optima (issue 19, the global search per case).
#
# rule figures_search  results/figures/search/{case}.png, one per case of TRAJECTORY_CASES (defined by
#                      trajectory.smk, included before this file): the sorted undershoots of the
#                      case's coarse and fine solves from its search table
#                      results/trajectories/search/{case}.parquet, the best and the search
#                      tolerance marked (perchpipe.stages.search_figures)

SEARCH_FIGURE_OUTPUTS = expand("results/figures/search/{case}.png", case=list(TRAJECTORY_CASES))
CONFIG_USES["figures_search"] = []


rule figures_search:
    input:
        table="results/trajectories/search/{case}.parquet",
    output:
        report(
            "results/figures/search/{case}.png",
            caption="../report/figures_search.rst",
            category="Chapter 3: perching trajectories",
            subcategory="Global search: local optima per case",
        ),
    log:
        "results/logs/figures/search/{case}.log",
    wildcard_constraints:
        case="|".join(TRAJECTORY_CASES) or "(?!)",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        code=code_hash("search_figures.py"),
    script:
        "../scripts/search_figures.py"
