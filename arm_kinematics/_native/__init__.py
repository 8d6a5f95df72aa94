"""Compiled kernels (C++17, CPython C API, no other dependency), built by setup.py.

Each ``<name>.cpp`` in this folder is one extension module ``arm_kinematics._native.<name>``.
``load(name)`` imports it. The pure-Python code they mirror stays in the package, named as
the textbook formulation, and the tests compare the two; a kernel that is missing (a build
without a compiler) is reported once, and the Python formulation answers instead.
"""
import importlib
import warnings

_loaded = {}


def load(name):
    """The compiled module ``name``, or None (one warning) when it was not built."""
    if name not in _loaded:
        try:
            _loaded[name] = importlib.import_module(f"{__name__}.{name}")
        except ImportError as error:
            warnings.warn(f"compiled kernel arm_kinematics._native.{name} is not built ({error}); "
                          "using the pure-Python formulation (run ./arm setup)", RuntimeWarning,
                          stacklevel=2)
            _loaded[name] = None
    return _loaded[name]
