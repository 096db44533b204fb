"""Adapter of rule wing_study: Snakemake job -> perchpipe.stages.wing_study.run (all logic lives there)."""

from pathlib import Path

from perchpipe.stages.wing_study import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    product=snakemake.wildcards.product,
    cfg=snakemake.params.cfg,
    output=snakemake.output[0],
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if run() logged nothing
