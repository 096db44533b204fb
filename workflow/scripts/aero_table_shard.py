"""Adapter of rule aero_table_shard: Snakemake job -> perchpipe.stages.aero.run_shard."""

from pathlib import Path

from perchpipe.stages.aero import run_shard

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run_shard(
    component=snakemake.wildcards.component,
    scatteritem=snakemake.wildcards.scatteritem,
    cfg=snakemake.params.cfg,
    geometry=snakemake.params.geometry,
    polars=dict(snakemake.input),
    output=snakemake.output[0],
    log_path=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)
