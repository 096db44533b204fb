"""Adapter of rule aero_table_gather: Snakemake job -> perchpipe.stages.aero.gather."""

from pathlib import Path

from perchpipe.stages.aero import gather

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

table = gather(
    component=snakemake.wildcards.component,
    inputs=list(snakemake.input),
    cfg=snakemake.params.cfg,
    geometry=snakemake.params.geometry,
    output=snakemake.output[0],
)
Path(snakemake.log[0]).write_text(f"gathered {len(snakemake.input)} shards into {len(table)} rows\n")
