"""Adapter of rule figures_search: Snakemake job -> perchpipe.stages.search_figures.run."""

from pathlib import Path

from perchpipe.stages.search_figures import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    table=snakemake.input.table,
    output=snakemake.output[0],
    case=snakemake.wildcards.case,
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
