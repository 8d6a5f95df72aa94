"""dynamics_server (node ``dynamics``): serves /compute_dynamics (arm_interfaces/srv/ComputeDynamics).

inverse mode: τ = M(q) q̈ + V(q, q̇) + G(q) + Jᵀ F_tool by the requested method;
forward mode: q̈ from τ. With compute_terms, also M, V and G. Arrays may be given in any joint
order named by joint_names; every malformed field is an INVALID_REQUEST naming it.
"""
import math
import time

import numpy as np
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeDynamics
from rclpy.node import Node

from arm_dynamics import forward_dynamics, inverse_dynamics, state_space_terms
from arm_ros.common import ROBOT_PARAMETERS, declare_robot, run_node

METHODS = ("newton_euler", "lagrange", "pinocchio")
MODES = ("inverse", "forward")
PARAMETERS = ROBOT_PARAMETERS


class RequestError(ValueError):
    pass


class Dynamics(Node):
    def __init__(self):
        super().__init__("dynamics")
        self.model = declare_robot(self)
        missing = [j.name for j in self.model.joints if j.inertial is None]
        if missing:
            raise ValueError(f"robot {self.model.name!r} has no inertial data for joint(s) "
                             f"{', '.join(missing)}: dynamics needs every link's mass distribution")
        # The first Newton–Euler call per model compiles its recursion (~30 ms): do it now,
        # not inside the first request.
        zeros = np.zeros(self.model.n)
        inverse_dynamics(self.model, zeros, zeros, zeros)
        self.zeros = zeros
        # an overflow is answered (check_finite_results), not printed as a RuntimeWarning; for the
        # whole process, which is this node alone: a per-call errstate costs more than the solve
        np.seterr(all="ignore")
        self.zeros.setflags(write=False)     # the shared empty velocity/acceleration: never modified
        state_space_terms(self.model, zeros, zeros)
        self.create_service(ComputeDynamics, "compute_dynamics", self.on_compute_dynamics)
        self.get_logger().info(f"{self.model.name}: serving /compute_dynamics")

    def order(self, joint_names):
        """Index map from the request's order to the model's; None (the identity) for an empty
        list or the model's own order."""
        if not joint_names or list(joint_names) == self.model.joint_names:
            return None
        names = list(joint_names)
        unknown = [n for n in names if n not in self.model.joint_names]
        if unknown:
            raise RequestError(f"joint_names: unknown joint(s) {', '.join(unknown)}")
        if sorted(names) != sorted(self.model.joint_names):
            missing = [n for n in self.model.joint_names if n not in names]
            raise RequestError(f"joint_names: must name every joint once; missing or repeated: "
                               f"{', '.join(missing) or 'duplicates'}")
        return np.array([names.index(n) for n in self.model.joint_names])

    def array(self, values, field, order, allow_empty):
        if len(values) == 0 and allow_empty:
            return self.zeros
        if len(values) != self.model.n:
            raise RequestError(f"{field}: needs {self.model.n} values, got {len(values)}")
        if not math.isfinite(sum(values)):     # one test for NaN, ±inf, and sums of huge values
            bad = [i for i, v in enumerate(values) if not math.isfinite(v)]
            if bad:
                raise RequestError(f"{field}: values must be finite, {field}[{bad[0]}] is {values[bad[0]]}")
        a = np.array(values, dtype=float)
        return a if order is None else a[order]

    def on_compute_dynamics(self, request, response):
        start = time.perf_counter()
        response.error_code.source = "dynamics"
        response.joint_names = list(request.joint_names) or self.model.joint_names
        try:
            method = request.method or "newton_euler"
            if method not in METHODS:
                raise RequestError(f"method: must be one of {', '.join(METHODS)}, got {method!r}")
            mode = request.mode or "inverse"
            if mode not in MODES:
                raise RequestError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
            order = self.order(request.joint_names)
            inputs = {"position": self.array(request.position, "position", order, allow_empty=False),
                      "velocity": self.array(request.velocity, "velocity", order, allow_empty=True)}
            f, n = request.tool_wrench.force, request.tool_wrench.torque
            wrench = np.array([f.x, f.y, f.z, n.x, n.y, n.z])
            if not math.isfinite(sum(wrench.tolist())):
                raise RequestError("tool_wrench: values must be finite")
            inputs["tool_wrench"] = wrench
            applied = wrench if wrench.any() else None     # no Jᵀ F term to add: the faster kernel
            q, qd = inputs["position"], inputs["velocity"]
            # the array the mode does not read is still checked when given: NaN is never let by
            unread = "effort" if mode == "inverse" else "acceleration"
            self.array(getattr(request, unread), unread, order, allow_empty=True)
            if mode == "inverse":
                qdd = inputs["acceleration"] = self.array(request.acceleration, "acceleration", order,
                                                          allow_empty=True)
                tau = inverse_dynamics(self.model, q, qd, qdd, method=method, tool_wrench=applied)
                outputs = {"effort": tau}
            else:
                tau = inputs["effort"] = self.array(request.effort, "effort", order, allow_empty=False)
                qdd = forward_dynamics(self.model, q, qd, tau, method=method, tool_wrench=applied)
                outputs = {"acceleration": qdd}
            if request.compute_terms:
                M, V, G = state_space_terms(self.model, q, qd, method=method)
                outputs.update(mass_matrix=M, velocity_terms=V, gravity_terms=G)
            check_finite_results(outputs, inputs)
        except RequestError as e:
            response.error_code.val = ErrorCode.INVALID_REQUEST
            response.error_code.message = response.message = str(e)
            return response
        if order is None:
            response.effort, response.acceleration = tau.tolist(), qdd.tolist()
        else:
            back = np.argsort(order)   # model order -> request order
            response.effort, response.acceleration = tau[back].tolist(), qdd[back].tolist()
        if request.compute_terms:
            if order is not None:
                M, V, G = M[np.ix_(back, back)], V[back], G[back]
            response.mass_matrix = M.ravel().tolist()
            response.velocity_terms = V.tolist()
            response.gravity_terms = G.tolist()
        response.error_code.val = ErrorCode.SUCCESS
        response.compute_time = time.perf_counter() - start
        return response


def check_finite_results(outputs, inputs):
    """RequestError when a result is not finite: finite inputs can still overflow float64 (a
    velocity of 1e300 squares to inf, and inf - inf is NaN). The message names the result and
    the input field of largest magnitude, the one to look at."""
    for name, value in outputs.items():
        if not np.all(np.isfinite(value)):
            field, biggest = max(((k, float(np.max(np.abs(v)))) for k, v in inputs.items()),
                                 key=lambda kv: kv[1])
            raise RequestError(f"{name}: not finite for these inputs (float64 overflow); the largest input "
                               f"is {field}, |{field}| up to {biggest:.6g}")


def main(args=None):
    run_node(Dynamics, args, PARAMETERS)


if __name__ == "__main__":
    main()
