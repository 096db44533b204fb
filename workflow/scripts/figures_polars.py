"""Adapter of rule figures_polars: Snakemake job -> perchpipe.stages.figures.render_polar_figure."""

import contextlib
import logging
import os
import traceback

os.environ.setdefault("MPLBACKEND", "Agg")  # no screen: render to files only

from perchpipe.stages.figures import render_polar_figure  # noqa: E402

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

with open(snakemake.log[0], "w", encoding="utf-8") as log:
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        logging.basicConfig(
            stream=log,
            level=logging.INFO,
            force=True,
            format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        )
        logging.captureWarnings(True)
        try:
            render_polar_figure(inputs=dict(snakemake.input), output=snakemake.output[0])
        except BaseException:
            traceback.print_exc(file=log)
            raise
