"""Calibration of the stand-in ARES-C's assumed ``[A]`` parameters to the published Chapter 2 behaviour (issue 18).

* :mod:`~perchpipe.calibration.keys`: which aircraft-file keys may be fitted (those the aero
  database does not depend on), dotted-key access (standard library only: the workflow imports it
  when it parses the config);
* :mod:`~perchpipe.calibration.targets`: the target table (``resources/dissertation/calibration_targets.csv``)
  and the metric of each target, from trim, stability and simulation frames;
* :mod:`~perchpipe.calibration.evaluate`: one cheap evaluation of every metric for a parameter vector
  (the database's interpolants built once);
* :mod:`~perchpipe.calibration.fit`: the bounded least-squares fit of the number targets and the
  post-hoc check of the qualitative ones.
"""
