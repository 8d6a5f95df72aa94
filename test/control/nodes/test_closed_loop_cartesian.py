"""One arm, three laws, switched at run time (bumpless) on real processes in lockstep
(friction-free PUMA 560, so the figures are the laws', not the stiction's):
- the integral term of computed torque removes a constant disturbance torque (F47), which
  without it leaves the steady error M⁻¹ d / K_p;
- active compliance (F57/F58) gives the displacement K_px⁻¹ F under an applied wrench;
- Cartesian control (F56) reaches a target along a straight line.
Gains change at run time through parameters; a bad value is refused with its reason."""
import numpy as np
from closed_loop_rig import Q0, Rig, frictionless_puma, set_mode, set_parameters
from geometry_msgs.msg import PoseStamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from arm_dynamics import mass_matrix
from arm_dynamics.actuator import armature_inertias
from arm_kinematics import RobotModel
from arm_ros.conversions import pose_from_transform

CT_KP = 2700.0                  # 1/s², the default computed-torque K_p


class LoopClock:
    """Where the lockstep loop is now: the stamp of the newest /joint_states delivered to this
    process, from a reader that keeps one sample. The rig's reader keeps them all and works
    through them in order, so under load its latest state lags the loop by up to a second of
    simulated time; a change made by a service call (a parameter, a mode) takes effect at the
    loop's time, which is this one (to within the transport's latency: a few cycles)."""

    def __init__(self, ros):
        self.ros, self.latest = ros, None
        ros.node.create_subscription(JointState, "/joint_states", self.on_state,
                                     QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))

    def on_state(self, msg):
        self.latest = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9

    def now(self):
        """The stamp of a state taken after this call."""
        self.latest = None
        self.ros.spin_until(lambda: self.latest is not None, 60.0, "a /joint_states taken now")
        return self.latest


def settle(rig, clock, seconds):
    """The pose `seconds` of simulated time after the loop's present (after the last change)."""
    rig.wait_until(clock.now() + seconds, f"{seconds} s of simulated time")
    return rig.states[-1][1]


def test_integral_compliance_and_cartesian_line(ros, tmp_path):
    path = frictionless_puma(tmp_path)
    model = RobotModel.from_yaml(path)
    rig = Rig(ros, robot=path, controller={"cartesian.kp": [2500.0], "cartesian.kv": [100.0]})
    clock = LoopClock(ros)
    q_hold = np.array(Q0)

    # Gains are parameters: a bad one is refused with the reason, a good one takes effect.
    [(ok, reason)] = set_parameters(rig, "arm_controller", {"computed_torque.kp": [-1.0]})
    print(f"\ncomputed_torque.kp = -1 refused: {reason}")
    assert not ok and "kp" in reason
    assert set_parameters(rig, "arm_controller", {"computed_torque.ki": [0.0]}) == [(True, "")]

    # F47: a constant disturbance torque on joints 2 and 3.
    d = np.array([0.0, 12.0, -6.0, 0.0, 0.0, 0.0])
    assert set_parameters(rig, "sim_driver", {"disturbance_torque": d.tolist()})[0][0]
    q = settle(rig, clock, 1.0)
    M = mass_matrix(model, q_hold) + np.diag(armature_inertias(model))
    predicted = np.linalg.solve(M, d) / CT_KP
    without = q - q_hold
    assert set_parameters(rig, "arm_controller", {"computed_torque.ki": [27000.0]}) == [(True, "")]
    q = settle(rig, clock, 1.5)
    with_integral = q - q_hold
    print(f"disturbance {d.tolist()} N·m: steady error without K_i {np.round(without, 6).tolist()} rad "
          f"(M⁻¹d/K_p predicts {np.round(predicted, 6).tolist()}); with K_i = 27,000 1/s³ "
          f"{np.abs(with_integral).max():.1e} rad")
    np.testing.assert_allclose(without, predicted, rtol=0.05, atol=2e-6)
    assert np.abs(with_integral).max() < 1e-5
    assert set_parameters(rig, "sim_driver", {"disturbance_torque": [0.0] * 6})[0][0]

    # F57/F58: compliance, K_px = 2,000 N/m along z of {B}; 20 N pushes the tool down.
    assert set_parameters(rig, "arm_controller", {"compliance.damping": [60.0, 60.0, 40.0, 4.0, 4.0, 4.0]}) \
        == [(True, "")]
    response = set_mode(rig, "compliance")
    assert response.success and response.previous_mode == "computed_torque", response.message
    q_start = settle(rig, clock, 1.0)           # the reference is the settled pose, not one still moving
    p_start = model.fk(q_start)[:3, 3]
    F = np.array([0.0, 0.0, -20.0])
    assert set_parameters(rig, "sim_driver", {"disturbance_wrench": F.tolist() + [0.0] * 3})[0][0]
    q = settle(rig, clock, 2.5)
    displacement = model.fk(q)[:3, 3] - p_start
    expected = F / 2000.0
    print(f"compliance: 20 N down → displacement {np.round(displacement * 1e3, 4).tolist()} mm, "
          f"K_px⁻¹F = {np.round(expected * 1e3, 4).tolist()} mm "
          f"({abs(displacement[2] / expected[2] - 1) * 100:.2f} % off)")
    assert abs(displacement[2] / expected[2] - 1.0) < 0.02
    assert np.abs(displacement[:2]).max() < 0.05 * abs(expected[2])   # second-order cross terms
    assert set_parameters(rig, "sim_driver", {"disturbance_wrench": [0.0] * 6})[0][0]

    # F56: a straight line to a target 10 cm along x and 5 cm down.
    assert set_mode(rig, "cartesian").success
    q_start = settle(rig, clock, 1.0)
    T_0 = model.fk(q_start)
    T_1 = T_0.copy()
    T_1[:3, 3] += [0.1, 0.0, -0.05]
    publisher = ros.node.create_publisher(PoseStamped, "/arm_controller/cartesian_target", 10)
    ros.wait_for_subscriber(publisher)
    t_sent = rig.now
    publisher.publish(PoseStamped(pose=pose_from_transform(T_1)))
    # The line is timed from its start, found in the states (the target reaches the loop when it
    # does): the tool 0.1 mm off where it was.
    moved = rig.wait_for_state(lambda t, q, qd, e: t > t_sent and np.linalg.norm(
        model.fk(q)[:3, 3] - T_0[:3, 3]) > 1e-4, after=len(rig.states) - 1, what="the line to start")
    rig.wait_until(rig.states[moved][0] + 2.0, "2 s of the line")
    q_end = rig.states[-1][1]
    p0, p1 = T_0[:3, 3], T_1[:3, 3]
    u = (p1 - p0) / np.linalg.norm(p1 - p0)
    points = np.array([model.fk(q)[:3, 3] for _, q, _, _ in rig.between(t_sent, rig.now)])
    along = np.clip((points - p0) @ u, 0.0, np.linalg.norm(p1 - p0))
    deviation = np.linalg.norm(points - (p0 + along[:, None] * u), axis=1).max()
    final = np.linalg.norm(model.fk(q_end)[:3, 3] - p1)
    rotation = np.linalg.norm(model.fk(q_end)[:3, :3] - T_0[:3, :3])
    print(f"cartesian line of {np.linalg.norm(p1 - p0) * 1e3:.1f} mm ({len(points)} states, "
          f"{along.max() * 1e3:.1f} mm covered): max deviation from the line {deviation * 1e6:.2f} µm, "
          f"final position error {final * 1e6:.2f} µm, orientation change {rotation:.1e}")
    assert along.max() > 0.999 * np.linalg.norm(p1 - p0)
    assert deviation < 1e-3 and final < 1e-3 and rotation < 1e-2
