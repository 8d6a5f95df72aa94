"""Force control against a 5,000 N/m plane (F52–F55) and hybrid position/force control (F51) on
real processes in lockstep (friction-free PUMA 560 joints; the plane has Coulomb friction 0.2).

The practical law F55, fed by the Cartesian decoupling (m = the arm's mass along the normal):
  m ẍ + m k_vf ẋ + (k_e + m k_pf) x = (1 + α) f_d − f_dist,   α = m k_pf / k_e,
so f_e → f_d with no disturbance, e_f = f_dist / (1 + α) under a constant one (F54), and with
k_vf = 2ω, ω² = k_pf + k_e/m, a step in f_d settles critically damped:
  f_e(t) = f_1 + (f_0 − f_1)(1 + ωt) e^{−ωt}.
Forces are read from /ft_sensor/wrench (tool on plane, in {T}) and turned into {B} with /joint_states.
"""
import numpy as np
from arm_interfaces.msg import ControllerState
from closed_loop_rig import DEEP, LOCKSTEP, Rig, frictionless_puma, set_mode, set_parameters
from geometry_msgs.msg import PoseStamped, WrenchStamped

from arm_control.controllers.force import critical_force_damping
from arm_dynamics import mass_matrix
from arm_dynamics.actuator import armature_inertias
from arm_kinematics import RobotModel
from arm_ros.conversions import pose_from_transform, vector_from_wrench

Q_CONTACT = [0.0, -0.8, -0.2, 0.0, -0.9, 0.0]   # rad: the tool points down at the plane
K_E, K_PF = 5000.0, 400.0
Z = np.array([0.0, 0.0, 1.0])


def mass_along(model, q, u):
    """m = 1 / (uᵀ J M⁻¹ Jᵀ u): the arm's mass along u with the other axes free."""
    J = model.jacobian(q, frame="base")[:3]
    M = mass_matrix(model, q) + np.diag(armature_inertias(model))
    return 1.0 / (u @ J @ np.linalg.solve(M, J.T) @ u)


def test_force_regulation_step_disturbance_and_hybrid_slide(ros, tmp_path):
    path = frictionless_puma(tmp_path)
    model = RobotModel.from_yaml(path)
    p_tool = model.fk(np.array(Q_CONTACT))[:3, 3]
    m = mass_along(model, np.array(Q_CONTACT), Z)
    alpha, omega = m * K_PF / K_E, np.sqrt(K_PF + K_E / m)
    k_vf = float(critical_force_damping(K_PF, K_E, m))
    gains = {f"{mode}.{k}": [v] for mode in ("force", "hybrid") for k, v in
             (("kp", 900.0), ("kv", 60.0), ("k_pf", K_PF), ("k_vf", k_vf), ("environment_stiffness", K_E))}
    rig = Rig(ros, robot=path, initial=Q_CONTACT, controller=gains, driver={
        "contact_plane_points": (p_tool + [0.0, 0.0, 0.001]).tolist(), "contact_plane_normals": Z.tolist(),
        "contact_stiffness": [K_E], "contact_friction": [0.2]})
    wrenches, controller_states = {}, []
    ros.node.create_subscription(WrenchStamped, "/ft_sensor/wrench", lambda w: wrenches.__setitem__(
        round((w.header.stamp.sec + w.header.stamp.nanosec * 1e-9) / LOCKSTEP), vector_from_wrench(w.wrench)),
        DEEP)
    ros.node.create_subscription(ControllerState, "/arm_controller/controller_state",
                                 controller_states.append, DEEP)
    target = ros.node.create_publisher(WrenchStamped, "/arm_controller/wrench_target", 10)
    ros.wait_for_subscriber(target)

    def push(newtons):
        msg = WrenchStamped()
        msg.wrench.force.z = -newtons          # in {C} = {B}: the tool pushes down
        target.publish(msg)

    def normal_forces(t0, t1):
        """(t, −f_z in {B}) of every state in [t0, t1]: the push of the tool on the plane, N."""
        out = []
        for t, q, _, _ in rig.between(t0, t1):
            w = wrenches.get(round(t / LOCKSTEP))
            if w is not None:
                out.append((t, -(model.fk(q)[:3, :3] @ w[:3])[2]))
        return np.array(out)

    response = set_mode(rig, "force", [0, 0, 1, 0, 0, 0], "base")
    assert response.success, response.message
    push(10.0)
    rig.wait_until(rig.now + 1.5, "the force to settle")
    f = normal_forces(rig.now - 0.1, rig.now)[:, 1]
    print(f"\nforce control, 10 N against {K_E:g} N/m: steady {f.mean():.4f} N "
          f"(error {10.0 - f.mean():.1e} N; F55 predicts 0 without disturbance); m = {m:.3f} kg, "
          f"α = {alpha:.3f}, ω = {omega:.2f} rad/s")
    assert abs(10.0 - f.mean()) < 0.02

    # A step to 15 N: critically damped, as predicted.
    push(15.0)
    ros.spin_until(lambda: controller_states and controller_states[-1].wrench_reference.force.z == -15.0,
                   30.0, "the loop to take the new set-point")
    t_step = next(s.header.stamp.sec + s.header.stamp.nanosec * 1e-9 for s in controller_states
                  if s.wrench_reference.force.z == -15.0)
    rig.wait_until(t_step + 1.0, "1 s after the step")
    response = normal_forces(t_step, t_step + 1.0)
    tau = response[:, 0] - t_step
    predicted = 15.0 - 5.0 * (1.0 + omega * tau) * np.exp(-omega * tau)
    outside = np.flatnonzero(np.abs(response[:, 1] - 15.0) > 0.25)    # 5 % of the step
    settle = tau[outside[-1] + 1] if len(outside) else 0.0
    settle_predicted = 4.744 / omega                                   # (1 + x) e^{−x} = 0.05
    deviation = np.abs(response[:, 1] - predicted).max()
    print(f"step 10 → 15 N: settles (±5 %) in {settle:.3f} s, predicted {settle_predicted:.3f} s; "
          f"max deviation from the predicted response {deviation:.3f} N; "
          f"overshoot {response[:, 1].max() - 15.0:.3f} N")
    assert abs(settle / settle_predicted - 1.0) < 0.25
    assert deviation < 0.5

    # A constant disturbance of 4 N pushing the tool into the plane: e_f = f_dist / (1 + α) (F54).
    assert set_parameters(rig, "sim_driver", {"disturbance_wrench": [0.0, 0.0, -4.0, 0.0, 0.0, 0.0]})[0][0]
    rig.wait_until(rig.now + 1.5, "the disturbed force to settle")
    f = normal_forces(rig.now - 0.1, rig.now)[:, 1].mean()
    e_f, e_predicted = 15.0 - f, -4.0 / (1.0 + alpha)
    print(f"4 N disturbance: steady error e_f = {e_f:.4f} N, "
          f"F54/F55 predict f_dist/(1 + α) = {e_predicted:.4f} N")
    assert abs(e_f / e_predicted - 1.0) < 0.05
    assert set_parameters(rig, "sim_driver", {"disturbance_wrench": [0.0] * 6})[0][0]

    # Hybrid: slide 6 cm along x (position) while pushing 10 N along z (force), μ = 0.2.
    assert set_mode(rig, "hybrid", [0, 0, 1, 0, 0, 0], "base").success
    push(10.0)
    rig.wait_until(rig.now + 1.0, "10 N again")
    T_0 = model.fk(rig.states[-1][1])
    T_1 = T_0.copy()
    T_1[:3, 3] += [0.06, 0.02, 0.0]
    line = ros.node.create_publisher(PoseStamped, "/arm_controller/cartesian_target", 10)
    ros.wait_for_subscriber(line)
    t_start = rig.now
    line.publish(PoseStamped(pose=pose_from_transform(T_1)))
    rig.wait_until(t_start + 2.5, "the slide")
    sliding = normal_forces(t_start + 0.2, t_start + 2.5)[:, 1]
    xy_end = model.fk(rig.states[-1][1])[:2, 3]
    print(f"hybrid slide (6, 2) cm at μ = 0.2: normal force {sliding.min():.3f} … {sliding.max():.3f} N "
          f"(10 N set), final x-y error {np.abs(xy_end - T_1[:2, 3]).max() * 1e3:.3f} mm")
    assert np.abs(sliding - 10.0).max() < 1.0
    assert np.abs(xy_end - T_1[:2, 3]).max() < 1e-3
