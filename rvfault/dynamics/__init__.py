"""Dynamics: the torsional model of the RV reducer, its defects and its solvers, in wings.

This layer imports only the package's ground floor (errors, units, _io, _checks). Inside it
the wings stand on each other in one direction, lowest first (``tests/test_architecture.py``
holds the order):

1. ``parts``: what a reducer is (design data, kinematics).
2. ``stiffness``: element laws (sun-planet mesh, cycloid-pin Hertz contact, cracked tooth and
   its finite-element check).
3. ``defects``: what is wrong with one built unit (error sources, fault classes, part errors,
   tolerance presets, local faults).
4. ``assembly``: the lumped torsional matrices shared by both models.
5. ``linear`` (the paper's model, its propagators and solvers) and ``contact`` (the
   pin-resolved one-sided contact model, its solver and compiled kernel): side by side, never
   importing each other.
6. ``drive``: the joint drive and its motion profiles (on the contact model).
7. ``presets`` (a module): the named reducers built from the wings.
8. ``checks``: the model against the paper, a measured reducer and scipy.

The public names of the layer are loaded on first use from the module that defines them, as
``rvfault`` does (``rvfault.dynamics.simulate_contact`` is
``rvfault.dynamics.contact.solver.simulate_contact``); no public name is a wing's name.
"""

from __future__ import annotations

import importlib

_LAZY = {
    "reducer_example": "rvfault.dynamics.parts.parameters",
    "paper_operating_point": "rvfault.dynamics.parts.parameters",
    "ReducerDesign": "rvfault.dynamics.parts.parameters",
    "OperatingPoint": "rvfault.dynamics.parts.parameters",
    "Geometry": "rvfault.dynamics.parts.parameters",
    "kinematics": "rvfault.dynamics.parts.kinematics",
    "ManufacturingErrors": "rvfault.dynamics.defects.error_sources",
    "UnitErrors": "rvfault.dynamics.defects.unit_errors",
    "get_tolerances": "rvfault.dynamics.defects.tolerances",
    "draw_part_errors": "rvfault.dynamics.defects.tolerances",
    "draw_equivalent_errors": "rvfault.dynamics.defects.fault_classes",
    "system_matrices": "rvfault.dynamics.assembly.matrices",
    "SystemMatrices": "rvfault.dynamics.assembly.matrices",
    "simulate": "rvfault.dynamics.linear.solver",
    "simulate_reference": "rvfault.dynamics.linear.solver",
    "modal_analysis": "rvfault.dynamics.linear.stability",
    "floquet_multipliers": "rvfault.dynamics.linear.stability",
    "simulate_contact": "rvfault.dynamics.contact.solver",
    "get_preset": "rvfault.dynamics.presets",
    "reducer_names": "rvfault.dynamics.presets",
}

__all__ = sorted(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value      # later look-ups bypass __getattr__
        return value
    raise AttributeError(f"module 'rvfault.dynamics' has no attribute {name!r}")


def __dir__():
    return __all__ + ["assembly", "checks", "contact", "defects", "drive", "linear", "parts",
                      "presets", "stiffness"]
