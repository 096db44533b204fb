"""Adapter of rule trajectory: Snakemake job -> perchpipe.stages.trajectory.run.run_case."""

from pathlib import Path

from perchpipe.stages.trajectory.run import run_case

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run_case(
    case=snakemake.params.case,
    cfg=snakemake.params.cfg,
    aircraft=snakemake.params.aircraft,
    wingbody=snakemake.input.wingbody,
    tail=snakemake.input.tail,
    calibration=snakemake.input.calibration,
    trim_sweep=snakemake.input.trim_sweep,
    batches=list(snakemake.input.batches),
    batch_timings=list(snakemake.params.batch_timings),
    output=snakemake.output[0],
    table=snakemake.output.table,
    log=snakemake.log[0],
    timings=snakemake.output.timings,
)
Path(snakemake.log[0]).touch(exist_ok=True)
