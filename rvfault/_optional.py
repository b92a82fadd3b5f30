"""One helper for optional dependencies (the ``extras`` of ``pyproject.toml``).

:func:`require` imports a module of an extra, or raises one readable
:class:`~rvfault.errors.ParameterError` naming the extra to install (the CLI's exit code 2).

Examples
--------
>>> require("math", "none").sqrt(4.0)
2.0
"""

from __future__ import annotations

import importlib

from .errors import ParameterError

__all__ = ["require"]


def require(module: str, extra: str):
    """``importlib.import_module(module)``, or a ParameterError naming ``extra``."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ParameterError(f"optional dependency {module.split('.')[0]}", "is not installed",
                             f"pip install 'rvfault[{extra}]'") from None
