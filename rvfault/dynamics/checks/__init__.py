"""The model against references: the paper's figures, a measured reducer and the scipy solvers.

- ``validation``: the model side by side with the reference paper and the catalogue
  (``rvfault validate``).
- ``calibration``: the healthy transmission error over an output revolution and the
  calibration of the ``calibrated`` tolerance preset against a measured reducer.
- ``timing``: speed and accuracy of the fast solvers against scipy (``rvfault bench``).

The top of the wing: imports every other wing and ``presets``; nothing in the wing imports it.
"""
