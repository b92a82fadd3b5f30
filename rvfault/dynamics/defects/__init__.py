"""What is wrong with one built unit: its part errors, their statistics and its local damage.

- ``error_sources``: the paper's eight tabulated manufacturing error sources and the composite
  transmission error ``e(t)`` they excite in the linear model (``ManufacturingErrors``).
- ``fault_classes``: the fault catalogue (classes, severities) and
  ``draw_equivalent_errors``, one unit's equivalent errors for the linear model.
- ``unit_errors``: ``UnitErrors``, the geometric deviation of every part of one unit in its
  own frame, for the pin-resolved contact model.
- ``tolerances``: tolerance presets (the statistics of part errors) and ``draw_part_errors``,
  one unit's part errors for the contact model, healthy or with a fault.
- ``local_faults``: worn or missing pins, lobe spalls, bearing-race defects and tooth cracks:
  sizes, packing and their characteristic frequencies.

Imports ``parts`` and ``stiffness``.
"""
