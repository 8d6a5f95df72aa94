"""The overspeed brake latches (issue 19): provoked on the closed-loop rig (sim_driver effort +
arm_controller, lockstep) by a large disturbance torque set at run time, it holds, applies no
effort and says why on ~/status whatever the controller commands, until ~/release; the running
goal ends naming the cause; after the release the loop runs again."""
import numpy as np
from closed_loop_rig import PUMA, Q0, Rig, duration, set_parameters
from diagnostic_msgs.msg import DiagnosticStatus
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.nodes.sim_driver import LATCHED
from arm_control.trajectory_execution import PATH_TOLERANCE_VIOLATED
from arm_kinematics import RobotModel

MODEL = RobotModel.from_yaml(PUMA)
PUSH = [0.0, 0.0, 0.0, 0.0, 0.0, 60.0]   # N·m on joint 6: about 3× its effort limit (21.3 N·m)
HELD = 2.0                               # s of simulated time the latch is watched for


def test_an_overspeed_trip_latches_until_release(ros):
    rig = Rig(ros)
    status = []
    ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status", status.append, LATCHED)
    hold = JointTrajectory(joint_names=list(MODEL.joint_names), points=[
        JointTrajectoryPoint(positions=Q0, time_from_start=duration(30.0))])
    handle = rig.send(hold)
    assert set_parameters(rig, "sim_driver", {"disturbance_torque": PUSH}) == [(True, "")]
    ros.spin_until(lambda: status and "overspeed" in status[-1].message, 60.0, "the overspeed trip")
    assert set_parameters(rig, "sim_driver", {"disturbance_torque": [0.0] * 6}) == [(True, "")]
    result = rig.result(handle)
    assert result.error_code == PATH_TOLERANCE_VIOLATED and "overspeed" in result.error_string, \
        result.error_string

    def braked(t, q, qd, effort):
        return not np.any(effort)
    driving = rig.wait_for_state(lambda *s: not braked(*s), 0, "the controller to drive")  # not start-up
    first = rig.wait_for_state(braked, driving, "the first braked state")
    t_trip = rig.states[first][0]
    rig.wait_until(t_trip + HELD, "the latch held for 2 s")
    during = rig.between(t_trip, t_trip + HELD)
    assert len(during) > 0.9 * HELD / 0.002, "the controller kept answering (lockstep)"
    assert all(not np.any(effort) for _, _, _, effort in during), "effort applied while latched"
    last = status[-1]
    assert last.level == DiagnosticStatus.ERROR and "overspeed" in last.message, last.message
    values = {kv.key: kv.value for kv in last.values}
    assert values["braked"] == "true" and values["brake"] == "overspeed", values
    assert "ignored /joint_commands: overspeed latched" in rig.driver.log()

    assert rig.trigger("/sim_driver/release").success
    released = rig.wait_for_state(lambda *s: not braked(*s), len(rig.states) - 1,
                                  "the driver to apply efforts again")
    ros.spin_until(lambda: status[-1].level == DiagnosticStatus.OK, 30.0, "the status after the release")
    t_release = rig.states[released][0]
    rig.wait_until(t_release + 0.5, "0.5 s after the release")
    after = rig.between(t_release, t_release + 0.5)
    assert all(np.any(effort) for _, _, _, effort in after), "braked again after the release"
    assert max(np.abs(qd).max() for _, _, qd, _ in after) < MODEL.velocity_limits.min()
    print(f"\ntripped at {t_trip:.3f} s, braked {t_release - t_trip:.3f} s of simulated time until "
          f"~/release; status while latched: {last.message!r}; goal: {result.error_string!r}")
