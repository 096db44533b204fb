"""Adapter of rule reproduction: Snakemake job -> perchpipe.stages.reproduction.run."""

from pathlib import Path

from perchpipe.stages.reproduction import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    inputs=dict(snakemake.input.items()),
    output=snakemake.output[0],
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if run() logged nothing
