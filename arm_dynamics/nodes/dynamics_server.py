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
from arm_kinematics.nodes.conversions import vector_from_wrench
from arm_kinematics.nodes.ros_common import ROBOT_PARAMETERS, declare_robot, run_node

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
        state_space_terms(self.model, zeros, zeros)
        self.create_service(ComputeDynamics, "/compute_dynamics", self.on_compute_dynamics)
        self.get_logger().info(f"{self.model.name}: serving /compute_dynamics")

    def order(self, joint_names):
        """Index map from the request's order to the model's; identity for an empty list."""
        if not joint_names:
            return np.arange(self.model.n)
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
            return np.zeros(self.model.n)
        if len(values) != self.model.n:
            raise RequestError(f"{field}: needs {self.model.n} values, got {len(values)}")
        a = np.asarray(values, dtype=float)[order]
        if not np.all(np.isfinite(a)):
            raise RequestError(f"{field}: values must be finite")
        return a

    def on_compute_dynamics(self, request, response):
        start = time.perf_counter()
        response.error_code.source = "dynamics"
        response.joint_names = list(request.joint_names) or list(self.model.joint_names)
        try:
            method = request.method or "newton_euler"
            if method not in METHODS:
                raise RequestError(f"method: must be one of {', '.join(METHODS)}, got {method!r}")
            mode = request.mode or "inverse"
            if mode not in MODES:
                raise RequestError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
            order = self.order(request.joint_names)
            q = self.array(request.position, "position", order, allow_empty=False)
            qd = self.array(request.velocity, "velocity", order, allow_empty=True)
            wrench = vector_from_wrench(request.tool_wrench)
            if not all(math.isfinite(v) for v in wrench):
                raise RequestError("tool_wrench: values must be finite")
            if mode == "inverse":
                qdd = self.array(request.acceleration, "acceleration", order, allow_empty=True)
                tau = inverse_dynamics(self.model, q, qd, qdd, method=method, tool_wrench=wrench)
            else:
                tau = self.array(request.effort, "effort", order, allow_empty=False)
                qdd = forward_dynamics(self.model, q, qd, tau, method=method, tool_wrench=wrench)
        except RequestError as e:
            response.error_code.val = ErrorCode.INVALID_REQUEST
            response.error_code.message = response.message = str(e)
            return response
        back = np.argsort(order)   # model order -> request order
        response.effort = tau[back].tolist()
        response.acceleration = qdd[back].tolist()
        if request.compute_terms:
            M, V, G = state_space_terms(self.model, q, qd, method=method)
            response.mass_matrix = M[np.ix_(back, back)].ravel().tolist()
            response.velocity_terms = V[back].tolist()
            response.gravity_terms = G[back].tolist()
        response.error_code.val = ErrorCode.SUCCESS
        response.compute_time = time.perf_counter() - start
        return response


def main(args=None):
    run_node(Dynamics, args, PARAMETERS)


if __name__ == "__main__":
    main()
