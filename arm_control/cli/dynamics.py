"""Rigid-body dynamics: joint efforts from motion, or accelerations from efforts (/compute_dynamics).

inverse (default): tau = M(q) qdd + V(q, qd) + G(q) + J^T F_tool; forward when --effort is
given: qdd from tau. Values are in the robot's joint order. --terms adds M(q), V and G.
ros2 CLI equivalent: ros2 service call /compute_dynamics arm_interfaces/srv/ComputeDynamics "{...}"
"""
from arm_control.cli._suite import session
from arm_control.cli.common import (
    Result,
    add_timeout_argument,
    check_answer,
    numbers,
)

EXAMPLES = """\
  arm-suite dynamics --q 0 -0.5 0.3 0 0.4 0                     # gravity torques G(q)
  arm-suite dynamics --q 0 -0.5 0.3 0 0.4 0 --qd 1 0 0 0 0 0 --qdd 0 2 0 0 0 0 --terms
  arm-suite dynamics --q 0 0 0 0 0 0 --effort 0 10 0 0 0 0 --method pinocchio --json"""


def add_arguments(parser):
    parser.add_argument("--q", nargs="+", type=float, required=True, metavar="Q",
                        help="joint positions (rad | m), joint order")
    parser.add_argument("--qd", nargs="+", type=float, default=[], metavar="QD",
                        help="joint velocities (rad/s | m/s); default zeros")
    parser.add_argument("--qdd", nargs="+", type=float, default=[], metavar="QDD",
                        help="joint accelerations (rad/s^2 | m/s^2); default zeros")
    parser.add_argument("--effort", nargs="+", type=float, default=[], metavar="TAU",
                        help="joint efforts (N m | N): forward dynamics")
    parser.add_argument("--wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "NX", "NY", "NZ"),
                        help="wrench the tool exerts on the environment, in {T} (N, N m)")
    parser.add_argument("--method", choices=("newton_euler", "lagrange", "pinocchio"),
                        default="newton_euler")
    parser.add_argument("--terms", action="store_true", help="also M(q), V(q, qd) and G(q)")
    add_timeout_argument(parser)


def run(args):
    from arm_interfaces.srv import ComputeDynamics

    from arm_ros.conversions import wrench_from_vector

    forward = bool(args.effort)
    request = ComputeDynamics.Request(position=args.q, velocity=args.qd, acceleration=args.qdd,
                                      effort=args.effort, mode="forward" if forward else "inverse",
                                      method=args.method, compute_terms=args.terms)
    if args.wrench:
        request.tool_wrench = wrench_from_vector(args.wrench)
    with session(args) as suite:
        response = suite.call(ComputeDynamics, "compute_dynamics", request, "dynamics_server")
    check_answer(response, suite.name("compute_dynamics"))
    data = {"mode": request.mode, "method": args.method, "joint_names": list(response.joint_names),
            "effort": list(response.effort), "acceleration": list(response.acceleration),
            "compute_time": response.compute_time}
    lines = ["joints: " + " ".join(response.joint_names)]
    if forward:
        lines.append(f"qdd [rad/s^2 | m/s^2] {numbers(response.acceleration)}")
    else:
        lines.append(f"tau [N m | N]         {numbers(response.effort)}")
    if args.terms:
        n = len(response.joint_names)
        M = [list(response.mass_matrix[r * n:(r + 1) * n]) for r in range(n)]
        data.update(mass_matrix=M, velocity_terms=list(response.velocity_terms),
                    gravity_terms=list(response.gravity_terms))
        lines += ["M(q) [kg m^2 | kg]:"] + ["  " + numbers(row) for row in M]
        lines += [f"V(q, qd) [N m | N]    {numbers(response.velocity_terms)}",
                  f"G(q) [N m | N]        {numbers(response.gravity_terms)}"]
    lines.append(f"({args.method}, {response.compute_time * 1e6:.0f} us)")
    return Result(data, "\n".join(lines))
