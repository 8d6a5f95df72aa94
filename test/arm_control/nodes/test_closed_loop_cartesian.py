"""One arm, three laws, switched at run time (bumpless) on real processes in lockstep
(friction-free PUMA 560, so the figures are the laws', not the stiction's):
- the integral term of computed torque removes a constant disturbance torque (F47), which
  without it leaves the steady error M⁻¹ d / K_p;
- active compliance (F57/F58) gives the displacement K_px⁻¹ F under an applied wrench;
- Cartesian control (F56) reaches a target along a straight line.
Gains change at run time through parameters; a bad value is refused with its reason."""
import numpy as np
import pytest
from closed_loop_rig import Q0, Rig, frictionless_puma, set_mode, set_parameters
from geometry_msgs.msg import PoseStamped

from arm_dynamics import mass_matrix
from arm_dynamics.actuator import armature_inertias
from arm_kinematics import RobotModel
from arm_ros.conversions import pose_from_transform

CT_KP = 2700.0                  # 1/s², the default computed-torque K_p


def settle(rig, seconds):
    rig.wait_until(rig.now + seconds, f"{seconds} s of simulated time")
    return rig.states[-1][1]


# settle() waits on the test's own view of /joint_states, which can lag the lockstep loop by up
# to a second under load (seen at load 7: 1 run in 3 failed), so a "settled" pose may be taken
# before a parameter change took effect. The e-stop test now finds its events in the states
# (Rig.wait_for_state); these steps have no such marker in the states, so one reported rerun.
@pytest.mark.flaky(reruns=1)
def test_integral_compliance_and_cartesian_line(ros, tmp_path):
    path = frictionless_puma(tmp_path)
    model = RobotModel.from_yaml(path)
    rig = Rig(ros, robot=path, controller={"cartesian.kp": [2500.0], "cartesian.kv": [100.0]})
    q_hold = np.array(Q0)

    # Gains are parameters: a bad one is refused with the reason, a good one takes effect.
    [(ok, reason)] = set_parameters(rig, "arm_controller", {"computed_torque.kp": [-1.0]})
    print(f"\ncomputed_torque.kp = -1 refused: {reason}")
    assert not ok and "kp" in reason
    assert set_parameters(rig, "arm_controller", {"computed_torque.ki": [0.0]}) == [(True, "")]

    # F47: a constant disturbance torque on joints 2 and 3.
    d = np.array([0.0, 12.0, -6.0, 0.0, 0.0, 0.0])
    assert set_parameters(rig, "sim_driver", {"disturbance_torque": d.tolist()})[0][0]
    q = settle(rig, 1.0)
    M = mass_matrix(model, q_hold) + np.diag(armature_inertias(model))
    predicted = np.linalg.solve(M, d) / CT_KP
    without = q - q_hold
    assert set_parameters(rig, "arm_controller", {"computed_torque.ki": [27000.0]}) == [(True, "")]
    q = settle(rig, 1.5)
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
    q_start = settle(rig, 1.0)           # the reference is the settled pose, not one still moving
    p_start = model.fk(q_start)[:3, 3]
    F = np.array([0.0, 0.0, -20.0])
    assert set_parameters(rig, "sim_driver", {"disturbance_wrench": F.tolist() + [0.0] * 3})[0][0]
    q = settle(rig, 2.5)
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
    q_start = settle(rig, 1.0)
    T_0 = model.fk(q_start)
    T_1 = T_0.copy()
    T_1[:3, 3] += [0.1, 0.0, -0.05]
    publisher = ros.node.create_publisher(PoseStamped, "/arm_controller/cartesian_target", 10)
    ros.wait_for_subscriber(publisher)
    t_sent = rig.now
    publisher.publish(PoseStamped(pose=pose_from_transform(T_1)))
    q_end = settle(rig, 2.0)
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
