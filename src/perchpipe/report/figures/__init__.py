"""The dissertation's figures, one module per chapter; they draw DataFrames and never read artifacts.

:mod:`~perchpipe.report.figures.style` holds the shared styling and the PNG writer,
:mod:`~perchpipe.report.figures.names` the figure names the workflow needs when it is parsed
(standard library only). :mod:`perchpipe.stages.figures` reads the artifacts and calls these.
"""
