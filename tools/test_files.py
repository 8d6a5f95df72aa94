"""Where a test file lives: tests mirror the package layout (test/<part>/.../test_x.py, e.g.
test/kinematics/test_model.py)."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_file(stem):
    """The path of test `stem` relative to the repository, e.g. test/kinematics/test_model.py."""
    return next(ROOT.glob(f"test/**/{stem}.py")).relative_to(ROOT).as_posix()
