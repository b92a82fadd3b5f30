"""The reference paper's linear model: its exact propagators, solvers and stability.

- ``propagator``: exact one-mesh-period maps of the periodic system augmented with its
  excitation.
- ``solver``: ``simulate``, the fast batched propagator solver, and the ``solve_ivp``/RK4
  references.
- ``stability``: modes of the mean system, Floquet multipliers, the start-up time.

Imports ``parts``, ``stiffness``, ``defects`` and ``assembly``; never the contact wing.
"""
