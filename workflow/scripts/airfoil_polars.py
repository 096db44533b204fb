"""Adapter of rule airfoil_polars: Snakemake job -> perchpipe.stages.polars.run (all logic lives there)."""

from pathlib import Path

from perchpipe.stages.polars import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    airfoil=snakemake.wildcards.airfoil,
    cfg=snakemake.params.cfg,
    output=snakemake.output[0],
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if run() logged nothing
