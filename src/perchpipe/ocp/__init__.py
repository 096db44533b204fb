"""Optimal control of Chapter 3: the perching problems, one collocation transcription, shooting, solvers.

problems: :mod:`~perchpipe.ocp.point_mass`, :mod:`~perchpipe.ocp.aircraft`,
:mod:`~perchpipe.ocp.aircraft_phases`, :mod:`~perchpipe.ocp.perch`; transcription:
:mod:`~perchpipe.ocp.transcription` (with :mod:`~perchpipe.ocp.mixing`), :mod:`~perchpipe.ocp.shooting`;
the global search: :mod:`~perchpipe.ocp.search` with :mod:`~perchpipe.ocp.point_mass_search` and
:mod:`~perchpipe.ocp.aircraft_search`; judging and refining a mesh: :mod:`~perchpipe.ocp.resimulation`,
:mod:`~perchpipe.ocp.refinement`; settings and solver: :mod:`~perchpipe.ocp.settings`, :mod:`~perchpipe.ocp.solver`.
"""
