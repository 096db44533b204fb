"""Adapter of rule trajectory_search: Snakemake job -> perchpipe.stages.trajectory.run.run_batch."""

from pathlib import Path

from perchpipe.stages.trajectory.run import run_batch

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run_batch(
    case=snakemake.params.case,
    cfg=snakemake.params.cfg,
    aircraft=snakemake.params.aircraft,
    wingbody=snakemake.input.wingbody,
    tail=snakemake.input.tail,
    calibration=snakemake.input.calibration,
    trim_sweep=snakemake.input.trim_sweep,
    batch=int(snakemake.wildcards.batch),
    output=snakemake.output[0],
    log=snakemake.log[0],
    timings=snakemake.output.timings,
)
Path(snakemake.log[0]).touch(exist_ok=True)
