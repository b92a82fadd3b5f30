"""rvfault: labelled vibration datasets for fault diagnosis of RV reducers.

The package imports nothing heavy at ``import rvfault``; the public names below are loaded on
first use and then cached in the package namespace. No public name is the name of a submodule
(the stage subpackages are ``dynamics``, ``rig``, ``signal``, ``datasets``, ``features`` and
``learn``), so importing a submodule never replaces a public function.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_LAZY = {
    "reducer_example": "rvfault.dynamics.parts.parameters",
    "paper_operating_point": "rvfault.dynamics.parts.parameters",
    "ReducerDesign": "rvfault.dynamics.parts.parameters",
    "OperatingPoint": "rvfault.dynamics.parts.parameters",
    "Geometry": "rvfault.dynamics.parts.parameters",
    "kinematics": "rvfault.dynamics.parts.kinematics",
    "ManufacturingErrors": "rvfault.dynamics.defects.error_sources",
    "system_matrices": "rvfault.dynamics.assembly.matrices",
    "SystemMatrices": "rvfault.dynamics.assembly.matrices",
    "simulate": "rvfault.dynamics.linear.solver",
    "simulate_reference": "rvfault.dynamics.linear.solver",
    "modal_analysis": "rvfault.dynamics.linear.stability",
    "floquet_multipliers": "rvfault.dynamics.linear.stability",
    "simulate_contact": "rvfault.dynamics.contact.solver",
    "get_preset": "rvfault.dynamics.presets",
    "reducer_names": "rvfault.dynamics.presets",
    "get_tolerances": "rvfault.dynamics.defects.tolerances",
    "draw_part_errors": "rvfault.dynamics.defects.tolerances",
    "UnitErrors": "rvfault.dynamics.defects.unit_errors",
    "draw_equivalent_errors": "rvfault.dynamics.defects.fault_classes",
    "load": "rvfault.datasets.reader",
    "iter_batches": "rvfault.datasets.reader",
}

#: names that were renamed: old name -> (module, new name); they warn and keep working
_RENAMED = {
    # two functions were called ``draw_unit``; the contact model's is the public one
    "draw_unit": ("rvfault.dynamics.defects.tolerances", "draw_part_errors"),
}

__all__ = sorted(_LAZY) + ["__version__"]


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value      # later look-ups bypass __getattr__
        return value
    if name in _RENAMED:
        import warnings

        module, new = _RENAMED[name]
        warnings.warn(f"rvfault.{name} is now rvfault.{new}", FutureWarning, stacklevel=2)
        return getattr(importlib.import_module(module), new)
    raise AttributeError(f"module 'rvfault' has no attribute {name!r}")


def __dir__():
    return __all__
