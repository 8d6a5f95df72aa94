"""Inverse kinematics (F14–F16): ``from arm_kinematics.ik import solve_ik``.

Modules: :mod:`~arm_kinematics.ik.goals` (goal checks, {S}/{T} → {W} mapping, F14),
:mod:`~arm_kinematics.ik.chain` (any chain → canonical modified DH; limits and seed ranking),
:mod:`~arm_kinematics.ik.pieper` (Pieper's closed form, F15, F16),
:mod:`~arm_kinematics.ik.planar` (planar 3R closed form),
:mod:`~arm_kinematics.ik.numeric` (Levenberg–Marquardt with restarts, compiled; numpy reference on Pinocchio),
:mod:`~arm_kinematics.ik.solve` (``solve_ik`` and ``IKResult``).
"""
from arm_kinematics.ik.solve import (
    NO_IK_SOLUTION,
    SOLVERS,
    SUCCESS,
    TIMED_OUT,
    IKResult,
    analytic_solver,
    solve_ik,
)

__all__ = ["solve_ik", "IKResult", "analytic_solver", "SOLVERS", "SUCCESS", "NO_IK_SOLUTION", "TIMED_OUT"]
