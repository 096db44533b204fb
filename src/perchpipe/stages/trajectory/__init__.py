"""The Chapter 3 perching study: cases from the config, one optimisation per case, artifacts.

A *case* (:class:`~perchpipe.stages.trajectory.cases.Case`) is one optimisation: a point mass, or
the conventional or morphing aircraft, with its α_max, T_max/W, final speed and c.g. The study's
cases come from the ``trajectories`` config section (:func:`~perchpipe.stages.trajectory.cases.cases`):
sweeps about a baseline, as in the dissertation's Figs 3.8–3.23:

* point mass: α_max at the baseline T/W, T/W at the baseline α_max, and the final speed; each
  solved over the start-speed scan ``point_mass.start_speeds`` (J(V0) is flat and multimodal),
  warm-started from its nested, less capable cases
  (:func:`~perchpipe.stages.trajectory.wiring.nested_predecessors`);
* conventional and morphing aircraft: c.g. {stable, neutral, unstable} at the baseline T/W,
  and T/W at the neutral c.g.

Modules, by concern:

* ``cases``: the cases and their validation; ``wiring``: the DAG wiring (warm-start graph, c.g.
  groups, the rules' input paths). Both are standard library only: Snakemake imports them when it
  parses the workflow, so this package's ``__init__`` imports nothing.
* ``solve``: problems, warm starts, which start wins, the aircraft case's solve.
* ``frames``: an optimum as a Parquet-ready frame; ``run``: :func:`~perchpipe.stages.trajectory.run.run_case`,
  the entry point of rule ``trajectory``; ``summary`` and ``claims``: rule ``trajectory_summary``.

A failed or infeasible case is written with its status; it never stops the workflow. Computer
times are run-dependent, so they stay out of the artifacts (``results/timings/trajectories/``,
read by nothing downstream), and a case artifact has the same bytes whenever its inputs are the same.
"""
