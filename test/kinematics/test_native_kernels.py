"""The compiled kernels are built by ./arm setup and import: a broken build fails here, not silently."""
import importlib
from pathlib import Path

import pytest

NATIVE = Path(__file__).resolve().parents[2] / "arm_kinematics" / "_native"
KERNELS = sorted(p.stem for p in NATIVE.glob("*.cpp"))


@pytest.mark.parametrize("name", KERNELS)
def test_every_kernel_is_built_and_imports(name):
    module = importlib.import_module(f"arm_kinematics._native.{name}")
    assert module.__file__.endswith(".so"), module.__file__
