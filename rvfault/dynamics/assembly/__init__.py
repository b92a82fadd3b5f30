"""The lumped-parameter torsional model's matrices, shared by the linear and the contact model.

- ``matrices``: ``J θ'' + C θ' + K(t) θ = F(t)`` of the three-crank reducer (coordinates,
  inertia, damping, the time-varying mesh stiffness, the error force vectors).

The linear wing solves these matrices as they are; the contact wing replaces their one-spring
cycloid stage by pin-resolved contacts. Imports ``parts`` and ``stiffness``.
"""
