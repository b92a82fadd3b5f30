"""The pin-resolved contact model: one-sided pin contacts, their solver and its compiled kernel.

- ``cycloid``: the cycloid stage's design (profile modification, pin and bearing stiffnesses)
  and the exact pin-disc geometry: clearance, normals, arms, rigid angles.
- ``model``: the equations of motion with per-pin one-sided springs and one load path per
  crank; static and quasi-static solves, the stiffness report.
- ``solver``: ``simulate_contact``, the implicit Newmark integration (period correction, the
  disc-mass table, lift-off sub-stepping) and its scipy reference.
- ``_kernel``: the compiled (numba) Newmark loop that ``solver`` drives.
- ``workspace``: reusable memory for the solver's output blocks over a loop of batches.

Imports ``parts``, ``stiffness``, ``defects`` and ``assembly``; never the linear wing.
"""
