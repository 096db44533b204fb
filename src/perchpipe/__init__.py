"""perchpipe: reproduce Wickenheiser's morphing-aircraft perching dissertation as a Snakemake pipeline."""

__version__ = "0.1.0"
