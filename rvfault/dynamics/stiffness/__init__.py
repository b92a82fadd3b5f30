"""Element stiffness laws: how one contact or one tooth pair resists load.

- ``mesh``: contact ratio and time-varying mesh stiffness ``k_sp(t)`` of the involute
  sun-planet pair (the paper's single/double-tooth table).
- ``cycloid``: cycloid-pin contact stiffness from Hertz line contact, profile curvature and the
  force arms of the pins, with the paper's one-spring equivalent ``k_cp = Σ k_ni l_i²``.
- ``tooth_crack``: mesh stiffness of a pair with a root-cracked tooth (potential energy).
- ``tooth_fe``: a plane-stress finite-element tooth with a root slit, the independent check of
  ``tooth_crack``.

Imports ``parts`` only.
"""
