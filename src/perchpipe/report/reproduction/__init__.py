"""The reproduction report: the dissertation's tables and claims against this run's artifacts.

:func:`perchpipe.stages.reproduction.build` writes ``results/reproduction.md`` from the Parquet
artifacts of the pipeline and two shipped reference tables, and from nothing else: every number
of ours is read from an artifact, every published number from an artifact that carries it
(Table 1.1, the c.p. shift) or from ``resources/dissertation/published.csv``. No result is typed
into this package.

Reference tables (input data, not results; each row cites the dissertation's table, figure or
text and the line of the OCR text ``../shared/seed/000_4dc25ea616b7d136.txt``), read by
:mod:`~perchpipe.report.reproduction.references`:

* ``published.csv``: ``id, chapter, item, published, published_max, unit, tolerance_kind,
  tolerance, source``, one row per published number and the tolerance it is judged with;
  ``tolerance_kind`` is one of :data:`~perchpipe.report.reproduction.verdicts.TOLERANCE_KINDS`.
* ``claims.csv``: ``id, chapter, figure, statement, source, check, threshold, criterion``, one
  row per qualitative claim; ``check`` says what decides it: ``artifact`` (an evaluator of
  ``evaluators_ch*``, keyed by the id), ``orderings`` (the row ``claim`` of
  ``results/trajectories/orderings.parquet``), ``summary`` (an evaluator of
  :mod:`~perchpipe.report.reproduction.evaluators_ch3` on
  ``results/trajectories/summary.parquet``) or ``none`` (no artifact column measures it).

Verdicts (:data:`~perchpipe.report.reproduction.verdicts.VERDICTS`):

* ``reproduced``: within the row's stated tolerance, or the claim holds on the artifacts;
* ``differs``: outside it, or the claim does not hold; the row gives the reason (short fixed
  analysis text keyed by row id, its numbers formatted from the artifacts);
* ``not reproducible``: the dissertation gives no clear number to compare with;
* ``not computed``: the config does not produce what the row needs (a maneuver that is not in
  ``trim.maneuvers``, a sweep without the needed values, trajectory cases that are not
  configured);
* ``not checked``: a claim that only a figure shows and no artifact column measures.

Modules: ``names`` (input keys, standard library only), ``inputs`` (what the evaluators read),
``references`` (the published values and claims), ``verdicts`` (tolerances, rows, the evaluator
registry), ``evaluators_ch1``/``evaluators_ch2``/``section_ch2``/``evaluators_ch3`` (each
chapter's rows) and ``render`` (Markdown). This ``__init__`` imports nothing, so that
:mod:`~perchpipe.report.reproduction.names` can be read when the workflow is parsed.
"""
