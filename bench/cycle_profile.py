"""One cycle of the loop end to end, in one process, without the executor: where the time goes.

The real SimDriver (effort, lockstep, 1 ms) and ArmController (computed torque) nodes are built
in this process and driven by hand: controller.on_state(the driver's last /joint_states), then
driver.on_command(the controller's last /joint_commands), which steps the physics and publishes.
Every publish really goes to DDS (no reader matched: the cost of a matched reader's transport is
in bench_control's figures, not here). perf_counter sections wrap the nodes' own methods from
outside; a cProfile of the same cycles lists the costliest functions.
"""
import cProfile
import io
import os
import pstats
import time
from collections import defaultdict

WARM_UP = 200
CYCLES = int(os.environ.get("ARM_BENCH_CYCLES", "3000"))


class Sections:
    """Total perf_counter time per named section: wraps a method or a publisher's publish."""

    def __init__(self):
        self.total = defaultdict(float)

    def wrap(self, owner, attribute, name):
        inner = getattr(owner, attribute)

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                self.total[name] += time.perf_counter() - start
        setattr(owner, attribute, timed)

    def clear(self):
        self.total.clear()

    def us(self, name, cycles):
        return self.total[name] / cycles * 1e6


def build_nodes(robot, q0):
    import rclpy
    from ros_harness import pick_domain_id

    from arm_control.nodes.arm_controller import ArmController
    from arm_control.nodes.sim_driver import SimDriver
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    parameters = {"robot": robot, "command_interface": "effort", "time_mode": "lockstep",
                  "lockstep_period": "0.001", "physics_rate": "1000.0", "match_timeout": "0.0",
                  "initial_positions": "[" + ",".join(repr(float(x)) for x in q0) + "]"}
    args = ["cycle_profile", "--ros-args"] + [w for k, v in parameters.items() for w in ("-p", f"{k}:={v}")]
    rclpy.init(args=args, domain_id=pick_domain_id())
    return SimDriver(), ArmController()


def instrument(driver, controller, sections, last):
    """Capture each node's last message (the other's input) and wrap the sections."""
    for node, publisher, key in ((driver, "state_pub", "state"), (controller, "command_pub", "command")):
        real = getattr(node, publisher).publish

        def capture(msg, real=real, key=key):
            last[key] = msg
            real(msg)
        getattr(node, publisher).publish = capture
    for owner, attribute, name in (
            (driver, "on_command", "driver.on_command"), (driver.sim, "run", "driver physics (sim.run)"),
            (driver, "check_overspeed", "driver check_overspeed"),
            (driver, "publish_state", "driver.publish_state"),
            (driver.clock_pub, "publish", "publish /clock"),
            (driver.wrench_pub, "publish", "publish /ft_sensor/wrench"),
            (driver.state_pub, "publish", "publish /joint_states"),
            (controller, "on_state", "controller.on_state"),
            (controller.loop, "cycle", "control law (loop.cycle)"),
            (controller.command_pub, "publish", "publish /joint_commands"),
            (controller, "publish_controller_state", "controller.publish_controller_state"),
            (controller.state_pub, "publish", "publish ~/controller_state")):
        sections.wrap(owner, attribute, name)


def run_cycles(driver, controller, last, n):
    for _ in range(n):
        controller.on_state(last["state"])
        driver.on_command(last["command"])


def report(sections, n):
    us = lambda name: sections.us(name, n)      # noqa: E731
    rows = [
        ("driver: command -> array (positions_from_joint_state), checks",
         us("driver.on_command") - us("driver physics (sim.run)") - us("driver check_overspeed")
         - us("driver.publish_state")),
        ("driver: physics, one 1 ms step", us("driver physics (sim.run)")),
        ("driver: check_overspeed", us("driver check_overspeed")),
        ("driver: build /clock, wrench, state messages (+ contact sensor)",
         us("driver.publish_state") - us("publish /clock") - us("publish /ft_sensor/wrench")
         - us("publish /joint_states")),
        ("driver: publish /clock", us("publish /clock")),
        ("driver: publish /ft_sensor/wrench", us("publish /ft_sensor/wrench")),
        ("driver: publish /joint_states", us("publish /joint_states")),
        ("controller: state -> arrays, checks, status",
         us("controller.on_state") - us("control law (loop.cycle)") - us("publish /joint_commands")
         - us("controller.publish_controller_state")),
        ("controller: control law + loop bookkeeping (loop.cycle)", us("control law (loop.cycle)")),
        ("controller: publish /joint_commands (tolist + publish)", us("publish /joint_commands")),
        ("controller: fill ~/controller_state",
         us("controller.publish_controller_state") - us("publish ~/controller_state")),
        ("controller: publish ~/controller_state", us("publish ~/controller_state")),
    ]
    total = us("driver.on_command") + us("controller.on_state")
    print(f"one cycle in-process, {n} cycles: {total:.0f} us per cycle "
          f"(driver {us('driver.on_command'):.0f}, controller {us('controller.on_state'):.0f}); "
          "no executor, no matched reader")
    for label, value in sorted(rows, key=lambda r: -r[1]):
        print(f"  {value:7.1f} us  {100 * value / total:4.1f} %  {label}")


def profile_cycle(robot, q0):
    import rclpy
    driver, controller = build_nodes(robot, q0)
    try:
        sections, last = Sections(), {}
        instrument(driver, controller, sections, last)
        driver.publish_state()
        run_cycles(driver, controller, last, WARM_UP)
        sections.clear()
        run_cycles(driver, controller, last, CYCLES)
        report(sections, CYCLES)
        profiler = cProfile.Profile()
        profiler.runcall(run_cycles, driver, controller, last, CYCLES)
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(14)
        lines = [line for line in out.getvalue().splitlines() if line.strip()]
        start = next(i for i, line in enumerate(lines) if line.lstrip().startswith("ncalls"))
        print(f"cProfile of {CYCLES} cycles, by own time (tottime; the perf_counter wrappers included):")
        print("\n".join("  " + line for line in lines[start:]))
    finally:
        driver.destroy_node()
        controller.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    import pathlib
    import sys
    root = pathlib.Path(__file__).resolve().parent.parent
    sys.path.insert(0, str(root / "test"))
    profile_cycle(str(root / "config" / "robots" / "puma560.yaml"), [0.0, -0.5, 0.3, 0.0, 0.4, 0.0])
