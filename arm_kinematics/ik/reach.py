"""A reach bound of a serial chain: a ball that holds every position the tip can take (F12).

The tip's pose is ^0_k T(q) · ^k_tip T = pre_1 · motion_1 · post_1 · pre_2 · … · post_k · ^k_tip T
(the factorisation of :mod:`arm_kinematics.model`). Rotations keep lengths, so by the triangle
inequality the tip's origin lies within

    radius = Σ_i (‖t(post_i)‖ + ‖t(pre_i)‖, i ≥ 2) + Σ_prismatic max(|lower|, |upper|) + ‖t(^k_tip T)‖

of the centre c = t(pre_1), the point where joint 1's axis leaves the base (a revolute joint 1
turns about an axis through c, so it never moves c). The bound is conservative by construction
— it never rejects a reachable goal — which is all IK needs from it: a goal beyond it gets
NO_IK_SOLUTION at once instead of a numeric search that spends the whole time budget.
"""
import math

import numpy as np

BOUND_SLACK = 1e-9      # relative: float rounding of the norms, never a real reach difference


def reach_ball(model, k, k_tip_T=None):
    """(centre (3,), radius in m) of a ball in {B} holding the origin of a frame on link k.

    radius is inf when a prismatic joint among 1..k has an infinite limit. k = 0: a fixed frame.
    """
    offset = 0.0 if k_tip_T is None else float(np.linalg.norm(np.asarray(k_tip_T)[:3, 3]))
    if k == 0:
        return (np.zeros(3) if k_tip_T is None else np.asarray(k_tip_T, float)[:3, 3].copy()), 0.0
    centre = np.array(model.pre[0][:3, 3], dtype=float)
    radius = offset
    for i in range(k):
        radius += float(np.linalg.norm(model.post[i][:3, 3]))
        if i > 0:
            radius += float(np.linalg.norm(model.pre[i][:3, 3]))
        if not model.is_revolute[i]:
            radius += max(abs(float(model.lower[i])), abs(float(model.upper[i])))
    return centre, radius


def beyond_reach(centre, radius, position, position_tolerance):
    """The distance from `centre` to `position` when it exceeds the ball (plus tolerance), else None."""
    x, y, z = (float(position[0]) - centre[0], float(position[1]) - centre[1],
               float(position[2]) - centre[2])
    distance = math.sqrt(x * x + y * y + z * z)
    if distance > radius * (1.0 + BOUND_SLACK) + position_tolerance:
        return distance
    return None
