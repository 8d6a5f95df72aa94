"""The references for bench_services: servers of the suite's service types that do no work and
answer the default response, on the executor ARM_EXECUTOR names (as the real servers are):
/bare/compute_fk, /bare/compute_ik, /bare/compute_dynamics, /bare/plan_trajectory.

    python -m bench.bare_servers
"""
from arm_ros.common import run_node

SERVICES = ("compute_fk", "compute_ik", "compute_dynamics", "plan_trajectory")


def _node_class():
    from arm_interfaces.srv import ComputeDynamics, ComputeFK, ComputeIK, PlanTrajectory
    from rclpy.node import Node

    class BareServers(Node):
        def __init__(self):
            super().__init__("bare_servers")
            for name, kind in zip(SERVICES, (ComputeFK, ComputeIK, ComputeDynamics, PlanTrajectory),
                                  strict=True):
                self.create_service(kind, f"/bare/{name}", lambda request, response: response)
    return BareServers


if __name__ == "__main__":
    run_node(_node_class(), None, ())
