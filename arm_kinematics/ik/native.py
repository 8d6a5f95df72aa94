"""The compiled closed forms (``arm_kinematics._native.analytic_ik``), built from the Python solvers.

The kernel is a port of :mod:`arm_kinematics.ik.pieper` and :mod:`arm_kinematics.ik.parallel`
(the textbook formulations, which stay and which the tests compare it with) together with what
:func:`arm_kinematics.ik.solve.solve_ik` does around them: goal and seed checks, the reach ball,
wrapping into the joint limits, the FK check, duplicates and ranking. It takes every constant
that does not depend on the goal from the Python solver object (so both derive them once, the
same way); its FK is a second formulation, the product of exponentials of the axes that
:func:`arm_kinematics.ik.parallel._poe` reads off the model at q = 0.
"""
import numpy as np

from arm_kinematics._native import load
from arm_kinematics.ik.chain import LIMIT_SLACK
from arm_kinematics.ik.parallel import _poe
from arm_kinematics.rotations import ROTATION_MATRIX_ATOL

PIEPER_CASES = {"a1=0": 0, "sin(alpha1)=0": 1, "quartic": 2}
PIEPER_SCALARS = ("ca1", "sa1", "ca2", "sa2", "ca3", "sa3", "ca4", "sa4", "ca5", "sa5", "a1", "a2", "a3",
                  "d2", "d4", "d6", "theta3", "d3", "kA", "kB", "k_const", "d4sa3",
                  "ca4ca5", "sa4sa5", "ca4sa5", "sa4ca5")


def _floats(values):
    return [float(v) for v in np.asarray(values, dtype=float).ravel()]


def pieper_constants(solver):
    """What :class:`~arm_kinematics.ik.pieper.PieperSolver` derived from the chain, as lists of floats."""
    constants = {name: [float(getattr(solver, name))] for name in PIEPER_SCALARS}
    constants.update(case_prismatic3_plain=[float(PIEPER_CASES[solver.case]), float(solver.prismatic3),
                                            float(solver.plain)],
                     prefix_inv=_floats(solver.prefix_inv), suffix_inv=_floats(solver.suffix_inv),
                     offsets=_floats(solver.offsets))
    return constants


def parallel_constants(solver):
    """What :class:`~arm_kinematics.ik.parallel.ParallelAxesSolver` derived, as lists of floats."""
    s = solver
    return {"reversed_rank": [float(s.reversed), float(s.rank)], "C": _floats(s.C), "RM_C": _floats(s.RM_C),
            "B_inverse": _floats(s.B_inverse if s.rank == 2 else np.zeros((2, 2))),
            "h": _floats(s.h_list), "p1_p12_p23_p34_p45_p56_p6N": _floats([s.p1, s.p12, s.p23, s.p34, s.p45,
                                                                           s.p56, s.p6N]),
            "e1": _floats(s.e1), "c5": _floats(s.c5), "sigma3": [s.sigma3], "sigma4": [s.sigma4],
            "d_position": [float(s.d_position)], "u_null": _floats(s.u_null), "u_other": _floats(s.u_other),
            "B_other": _floats(s.B_other), "sp3": _floats(s.sp3)}


def chain_constants(model, limits, mid_limits, duplicate):
    """FK (product of exponentials at q = 0), joint limits (:class:`JointLimits` rows), default seed."""
    h, p, M = _poe(model)
    return {"revolute": [float(r) for r in model.is_revolute], "kind": [float(k) for _, _, k in limits.rows],
            "lower": [lo for lo, _, _ in limits.rows], "upper": [hi for _, hi, _ in limits.rows],
            "h": _floats(h), "p": _floats(p), "M": _floats(M), "mid": _floats(mid_limits),
            "slack_atol_duplicate": [LIMIT_SLACK, ROTATION_MATRIX_ATOL, duplicate]}


def compiled_closed_form(model, solver, name, limits, mid_limits, duplicate):
    """The kernel's ClosedForm for a Pieper or parallel-axes `solver` of `model`, else None.

    None also when the kernel is not built (``arm_kinematics._native.load`` warns once): solve_ik
    then runs the Python formulation.
    """
    if name not in ("pieper", "parallel_axes") or model.n != 6:
        return None
    kernel = load("analytic_ik")
    if kernel is None:
        return None
    constants = pieper_constants(solver) if name == "pieper" else parallel_constants(solver)
    return kernel.ClosedForm(name, chain_constants(model, limits, mid_limits, duplicate), constants)

