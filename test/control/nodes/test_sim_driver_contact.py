"""The contact environment: the plane's wrench (pure), its push-back in the effort interface
against an independent formulation, and /ft_sensor/wrench from a real sim_driver process."""
import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from robot_samples import ROBOTS
from sensor_msgs.msg import JointState

from arm_control.contact import ContactPlane, ForceSensor, contact_force_B, planes_from_parameters
from arm_control.simulation import DynamicJointSimulator
from arm_dynamics import gravity_torques
from arm_dynamics.pinocchio_backend import forward_dynamics_pinocchio
from arm_kinematics import RobotModel
from arm_ros.common import RELIABLE
from arm_ros.conversions import vector_from_wrench

FLOOR = ContactPlane(np.zeros(3), np.array([0.0, 0.0, 1.0]), 5000.0, damping=20.0, friction=0.5)


def test_spring_damper_and_friction_of_one_plane():
    # 2 mm deep, sinking at 1 cm/s and sliding along x at 10 cm/s.
    f = contact_force_B([FLOOR], np.array([0.3, 0.0, -0.002]), np.array([0.1, 0.0, -0.01]))
    f_n = 5000.0 * 0.002 + 20.0 * 0.01
    # What the tool exerts: down into the floor, and friction drags the floor along +x.
    np.testing.assert_allclose(f, [0.5 * f_n * 0.1 / np.hypot(0.1, 1e-3), 0.0, -f_n], rtol=1e-12)
    assert not contact_force_B([FLOOR], np.array([0.0, 0.0, 0.001]), np.zeros(3)).any(), "above: no contact"
    # Leaving fast: a damper may not pull the tool back in.
    assert not contact_force_B([FLOOR], np.array([0.0, 0.0, -1e-4]), np.array([0.0, 0.0, 1.0])).any()


def test_plane_parameters_are_checked_and_name_the_field():
    planes = planes_from_parameters([0, 0, 0.1], [0, 0, 2.0], [5000.0], [], [])
    np.testing.assert_allclose(planes[0].normal_B, [0, 0, 1.0])
    for args, text in ((([0, 0], [0, 0, 1], [1.0], [], []), "contact_plane_points"),
                       (([0, 0, 0], [0, 0, 0], [1.0], [], []), "non-zero normal"),
                       (([0, 0, 0], [0, 0, 1], [-1.0], [], []), "contact_stiffness"),
                       (([0, 0, 0], [0, 0, 1], [1.0], [1.0, 2.0], []), "contact_damping")):
        with pytest.raises(ValueError, match=text):
            planes_from_parameters(*args)


def test_seeded_sensor_noise_has_its_standard_deviation_and_repeats():
    a, b = ForceSensor(0.5, 0.01, seed=3), ForceSensor(0.5, 0.01, seed=3)
    samples = np.array([a.measure(np.zeros(6)) for _ in range(4000)])
    np.testing.assert_allclose(samples.std(axis=0), [0.5] * 3 + [0.01] * 3, rtol=0.06)
    np.testing.assert_array_equal(samples[0], b.measure(np.zeros(6)))


def test_the_plane_pushes_back_through_the_dynamics_as_a_tool_wrench():
    """ABA with the contact force equals Pinocchio's own tool-wrench path (independent code), and
    an arm pressing with Jᵀ f settles where the spring carries f."""
    planar = RobotModel.from_yaml(ROBOTS / "planar_3r.yaml")
    q0 = np.array([0.3, 0.9, -0.6])
    floor = ContactPlane(planar.fk(q0)[:3, 3], np.array([0.0, 1.0, 0.0]), 5000.0, damping=50.0)
    sim = DynamicJointSimulator(planar, q0, planes=[floor])
    f_push = np.array([0.0, -10.0, 0.0])                  # the tool pushes 10 N down (gravity is −y)
    for _ in range(3000):
        q = sim.state.position
        tau = gravity_torques(planar, q) + planar.jacobian(q, frame="base")[:3].T @ f_push \
            - 2.0 * sim.state.velocity                    # joint damping: come to rest
        sim.command(tau, np.ones(3, dtype=bool))
        sim.step(1e-3)
    q, qd = sim.state.position, sim.state.velocity
    wrench_T = sim.measure_contact()
    R_BT = planar.fk(q)[:3, :3]
    np.testing.assert_allclose(R_BT @ wrench_T[:3], f_push, atol=0.05)
    depth = floor.point_B[1] - planar.fk(q)[1, 3]
    assert depth == pytest.approx(10.0 / 5000.0, rel=0.01)
    pinned = forward_dynamics_pinocchio(planar, q, qd, sim.state.effort, tool_wrench=wrench_T,
                                        with_armature=True)
    mine = sim.pin.aba(sim.pin_model, sim.data, q, qd, sim.state.effort, sim.fext)
    np.testing.assert_allclose(mine, pinned, atol=1e-9)
    print(f"\npressing 10 N on 5,000 N/m: penetration {depth * 1e3:.4f} mm (F/k_e = 2 mm), "
          f"sensor {np.round(R_BT @ wrench_T[:3], 4).tolist()} N in {{B}}")


def test_the_driver_publishes_the_penetration_wrench_in_the_tool_frame(ros):
    """Position interface: no push-back, but the sensor reads k_e × depth in {T}, with noise."""
    path = str(ROBOTS / "planar_3r.yaml")
    planar = RobotModel.from_yaml(path)
    q = np.array([0.3, 0.9, -0.6])
    y_tool = float(planar.fk(q)[1, 3])
    ros.start("sim_driver", {"robot": path, "publish_rate": 200.0, "initial_positions": q.tolist(),
                             "contact_plane_points": [0.0, y_tool + 0.003, 0.0],
                             "contact_plane_normals": [0.0, 1.0, 0.0], "contact_stiffness": [5000.0],
                             "ft_force_noise": 0.2, "ft_noise_seed": 7})
    wrenches = []
    ros.node.create_subscription(WrenchStamped, "/ft_sensor/wrench", wrenches.append, RELIABLE)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: len(wrenches) > 300, 30.0, "300 wrench messages")
    ros.wait_for_subscriber(commands)
    measured = np.array([vector_from_wrench(w.wrench) for w in wrenches[-300:]])
    expected_T = planar.fk(q)[:3, :3].T @ np.array([0.0, -5000.0 * 0.003, 0.0])
    assert wrenches[-1].header.frame_id == planar.tool_frame
    np.testing.assert_allclose(measured[:, :3].mean(axis=0), expected_T, atol=0.06)
    assert measured[:, 0].std() == pytest.approx(0.2, rel=0.25)
    print(f"\n3 mm into 5,000 N/m: mean {np.round(measured[:, :3].mean(axis=0), 3).tolist()} N in {{T}} "
          f"(expected {np.round(expected_T, 3).tolist()}), noise std {measured[:, 0].std():.3f} N (0.2)")
    # Moving out of the plane: no contact, only noise.
    commands.publish(JointState(name=list(planar.joint_names), position=[0.3, 1.3, -0.6]))
    ros.spin_until(lambda: abs(vector_from_wrench(wrenches[-1].wrench)[1]) < 1.5
                   and len(wrenches) > 400, 30.0, "the contact to end")
