"""Pieper's closed-form inverse kinematics (F16), with the tangent half-angle substitution (F15).

Craig §4.6: when the axes of joints 4, 5, 6 meet in one point (a spherical wrist), the wrist
centre ^0P_4ORG depends on joints 1–3 only, so the position and the orientation problems
separate. With the chain in canonical modified DH (:mod:`arm_kinematics.ik.chain`; either DH
convention or a URDF comes in), and ^3P_4ORG = [a3, −sα3 d4, cα3 d4]ᵀ:

    ^0P_4ORG = Rz(θ1) [g1, g2, g3]ᵀ,   g = ^1_2T(θ2) [f1, f2, f3, 1]ᵀ,   f = ^2_3T(θ3) ^3P_4ORG
    r = x² + y² + z² = 2 a1 (c2 f1 − s2 f2) + k3,     z = sα1 (s2 f1 + c2 f2) + k4,

with k3 = f1² + f2² + (f3 + d2)² + a1², k4 = cα1 (f3 + d2), functions of joint 3 only. Then

* a1 = 0:  r = k3(θ3), affine in (cos θ3, sin θ3) — two θ3 in closed form (PUMA 560);
* sα1 = 0: z = k4(θ3), likewise;
* otherwise ((r − k3)/2a1)² + ((z − k4)/sα1)² = f1² + f2², a quartic in u3 = tan(θ3/2)
  after F15 (cos θ = (1 − u²)/(1 + u²), sin θ = 2u/(1 + u²)).

A prismatic joint 3 (Stanford arm) takes d3 as the unknown instead: k3 is quadratic in d3, the
general case a quartic in d3. Each θ3 (d3) gives θ2 from the remaining equation(s) and θ1 from
atan2. The wrist (as Craig's PUMA solution, §4.7, but for any angles α3, α4, α5) solves
Rx(α3)ᵀ ^3_6R = Rz(θ4) Rx(α4) Rz(θ5) Rx(α5) Rz(θ6) — a Z-X-Z-like Euler set with two
branches (the wrist flip). Up to 4 × 2 = 8 solutions. Degenerate configurations (shoulder,
wrist singularity) take the free angle from the seed.

This is the textbook formulation. solve_ik runs its compiled port
(arm_kinematics/_native/analytic_ik_pieper.hpp, built from this solver's constants by
:mod:`arm_kinematics.ik.native`) unless the kernel is not built; the tests compare the two
(test/kinematics/test_ik_native.py).
"""
import math

import numpy as np

from arm_kinematics.ik.chain import modified_dh_chain
from arm_kinematics.transforms import inverse_transform

LENGTH_TOLERANCE = 1e-9      # m: an a_i or d_i this small is zero (intersecting axes)
SINE_TOLERANCE = 1e-9        # |sin α| this small: parallel axes
REACH_SLACK = 1e-7           # |cos| up to 1 + this is clipped (goals on the workspace boundary)
SINGULAR = 1e-24             # squared length below which a direction is undefined (singularity)


def _cos_sin_solutions(A, B, K):
    """The angles ψ with A cos ψ + B sin ψ = K (0, 1 or 2 of them)."""
    rho = math.hypot(A, B)
    if rho == 0.0:
        return ()
    kappa = K / rho
    if abs(kappa) > 1.0 + REACH_SLACK:
        return ()
    kappa = max(-1.0, min(1.0, kappa))
    phi, delta = math.atan2(B, A), math.acos(kappa)
    return (phi + delta, phi - delta) if delta > 0.0 else (phi,)


def _polish_real_roots(poly, roots):
    """Real parts of the (nearly) real roots of `poly` (highest power first), Newton-polished."""
    dpoly = np.polyder(poly)
    out = []
    for root in roots:
        if abs(root.imag) > 1e-5 * (1.0 + abs(root.real)):
            continue
        x = root.real
        for _ in range(3):
            slope = np.polyval(dpoly, x)
            if slope == 0.0:
                break
            x -= np.polyval(poly, x) / slope
        out.append(float(x))
    return out


def _affine_over_denominator(k0, kc, ks):
    """F15: numerator in u of k0 + kc cos ψ + ks sin ψ over (1 + u²), u = tan(ψ/2)."""
    return np.array([k0 - kc, 2.0 * ks, k0 + kc])


class PieperSolver:
    """F16. All closed-form solutions of a 6-joint arm with a spherical wrist (RRR or RRP arm).

    Build with :func:`pieper_solver`, which checks the geometry; :meth:`solve` takes ^B_N T
    of the wrist frame and returns every solution as joint values of the model.
    """

    def __init__(self, model, chain):
        self.chain = chain
        self.prefix_inv = inverse_transform(chain.prefix)
        self.suffix_inv = inverse_transform(chain.suffix)
        self.plain = bool(np.array_equal(chain.prefix, np.eye(4)) and np.array_equal(chain.suffix, np.eye(4)))
        al, a, th, d = chain.alpha, chain.a, chain.theta, chain.d
        self.offsets = [float(t if rev else dd) for t, dd, rev in zip(th, d, chain.is_revolute, strict=True)]
        self.prismatic3 = not chain.is_revolute[2]
        self.ca1, self.sa1 = math.cos(al[1]), math.sin(al[1])
        self.ca2, self.sa2 = math.cos(al[2]), math.sin(al[2])
        self.ca3, self.sa3 = math.cos(al[3]), math.sin(al[3])
        self.ca4, self.sa4 = math.cos(al[4]), math.sin(al[4])
        self.ca5, self.sa5 = math.cos(al[5]), math.sin(al[5])
        self.a1, self.a2, self.a3 = a[1], a[2], a[3]
        self.d2, self.d4, self.d6 = d[1], d[3], d[5]
        self.theta3, self.d3 = th[2], d[2]       # the fixed one of the pair is used
        if abs(self.a1) <= LENGTH_TOLERANCE:
            self.case = "a1=0"
        elif abs(self.sa1) <= SINE_TOLERANCE:
            self.case = "sin(alpha1)=0"
        else:
            self.case = "quartic"
        # r = k3 as A c3 + B s3 + C (revolute joint 3) or w² + 2 d2 cα2 w + K0 (prismatic, w = d4 cα3 + d3)
        sa3d4 = self.sa3 * self.d4
        self.kA = 2.0 * self.a2 * self.a3 - 2.0 * self.d2 * self.sa2 * sa3d4
        self.kB = 2.0 * self.a2 * sa3d4 + 2.0 * self.d2 * self.sa2 * self.a3
        self.k_const = self.a1 ** 2 + self.a2 ** 2 + self.a3 ** 2 + sa3d4 ** 2 + self.d2 ** 2
        # per-model constants of the hot path (the solver is cached per model): same expressions,
        # same rounding, as when they were derived per call
        self.d4sa3 = self.d4 * self.sa3
        if not self.prismatic3:
            w = self.ca3 * self.d4 + self.d3                  # w = d4 cα3 + d3 is constant
            self.w3 = w
            self.sa2w, self.ca2w = self.sa2 * w, self.ca2 * w
            self.C3 = self.k_const + w * w + 2.0 * self.d2 * self.ca2 * w   # k3 − (A c3 + B s3)
        self.ca4ca5, self.sa4sa5 = self.ca4 * self.ca5, self.sa4 * self.sa5
        self.ca4sa5, self.sa4ca5 = self.ca4 * self.sa5, self.sa4 * self.ca5
        self.fast_a1_zero = (self.case == "a1=0" and not self.prismatic3      # inlined below: needs ρ > 0
                             and math.hypot(self.kA, self.kB) > 0.0)
        # one tuple unpack per call is cheaper than a dozen attribute loads
        self.wrist_constants = (self.ca1, self.sa1, self.ca2, self.sa2, self.ca3, self.sa3,
                                self.ca4, self.sa4, self.ca5, self.sa5,
                                self.ca4ca5, self.sa4sa5, self.ca4sa5, self.sa4ca5, self.offsets)
        if self.fast_a1_zero:
            self.position_constants = (self.offsets, self.a2, self.a3, self.d4sa3, self.ca2, self.sa2,
                                       self.sa2w, self.ca2w, self.d2, self.a1, self.ca1, self.sa1,
                                       math.hypot(self.kA, self.kB), math.atan2(self.kB, self.kA), self.C3)

    # ---- the position subproblem (joints 1–3) -------------------------------------------------
    def _f(self, c3, s3, w):
        """f = ^2_3T ^3P_4ORG (Craig §4.6) from cos θ3, sin θ3 and w = d4 cα3 + d3."""
        a3, d4sa3 = self.a3, self.d4sa3
        u = a3 * s3 - d4sa3 * c3
        return (a3 * c3 + d4sa3 * s3 + self.a2, self.ca2 * u - self.sa2 * w, self.sa2 * u + self.ca2 * w)

    def _joint3_candidates(self, r, z):
        """(θ3, w) pairs solving the joint-3 equation of the current case."""
        ca3d4 = self.ca3 * self.d4
        if not self.prismatic3:
            w = ca3d4 + self.d3
            if self.case == "a1=0":
                return [(t, w) for t in _cos_sin_solutions(self.kA, self.kB, r - self.C3)]
            if self.case == "sin(alpha1)=0":
                # z cα1 = f3 + d2 = sα2 (a3 s3 − d4 sα3 c3) + cα2 w + d2
                K = z * self.ca1 - self.d2 - self.ca2 * w
                return [(t, w) for t in _cos_sin_solutions(-self.sa2 * self.d4 * self.sa3,
                                                           self.sa2 * self.a3, K)]
            return [(t, w) for t in self._quartic_revolute(r, z, w)]
        t = self.theta3
        c3, s3 = math.cos(t), math.sin(t)
        u = self.a3 * s3 - self.d4 * self.sa3 * c3
        K0 = (self.k_const + self.kA * c3 + self.kB * s3)
        if self.case == "a1=0":
            b = self.d2 * self.ca2                       # w² + 2 b w + K0 − r = 0
            disc = b * b - K0 + r
            if disc < -REACH_SLACK * max(1.0, r):
                return []
            root = math.sqrt(max(disc, 0.0))
            return [(t, -b + root), (t, -b - root)] if root > 0.0 else [(t, -b)]
        if self.case == "sin(alpha1)=0":
            if abs(self.ca2) <= SINE_TOLERANCE:
                return []
            return [(t, (z * self.ca1 - self.d2 - self.sa2 * u) / self.ca2)]
        f1 = self.a3 * c3 + self.d4 * self.sa3 * s3 + self.a2
        # ((r − k3)/2a1)² + ((z − k4)/sα1)² − f1² − f2² = 0 as a quartic in w
        r_minus_k3 = np.array([-1.0, -2.0 * self.d2 * self.ca2, r - K0])
        z_minus_k4 = np.array([-self.ca1 * self.ca2, z - self.ca1 * (self.d2 + self.sa2 * u)])
        f2 = np.array([-self.sa2, self.ca2 * u])
        poly = (np.polymul(r_minus_k3, r_minus_k3) / (4.0 * self.a1 ** 2)
                + np.pad(np.polymul(z_minus_k4, z_minus_k4) / self.sa1 ** 2, (2, 0))
                - np.pad(np.polymul(f2, f2), (2, 0)) - np.array([0.0, 0.0, 0.0, 0.0, f1 * f1]))
        return [(t, w) for w in _polish_real_roots(poly, np.roots(poly))]

    def _quartic_revolute(self, r, z, w):
        """F15: the general case as a quartic in u3 = tan(θ3/2); θ3 = π is checked separately."""
        a3, d4sa3 = self.a3, self.d4 * self.sa3
        C = self.k_const + w * w + 2.0 * self.d2 * self.ca2 * w
        N_r = _affine_over_denominator(r - C, -self.kA, -self.kB)              # r − k3
        cz = z - self.ca1 * (self.d2 + self.ca2 * w)                           # z − k4
        N_z = _affine_over_denominator(cz, self.ca1 * self.sa2 * d4sa3, -self.ca1 * self.sa2 * a3)
        N_f1 = _affine_over_denominator(self.a2, a3, d4sa3)
        N_f2 = _affine_over_denominator(-self.sa2 * w, -self.ca2 * d4sa3, self.ca2 * a3)
        poly = (np.polymul(N_r, N_r) / (4.0 * self.a1 ** 2) + np.polymul(N_z, N_z) / self.sa1 ** 2
                - np.polymul(N_f1, N_f1) - np.polymul(N_f2, N_f2))
        scale = np.max(np.abs(poly))
        if scale == 0.0:
            return []
        thetas = [2.0 * math.atan(u) for u in _polish_real_roots(poly, np.roots(poly))]
        if abs(poly[0]) <= 1e-9 * scale:                # a root near u = ∞, i.e. θ3 = π
            thetas.append(math.pi)
        return thetas

    def _shoulder(self, f, r, z, px, py, seed_psi):
        """(ψ1, ψ2, cos ψ2, sin ψ2) that put the wrist centre at p, for one solution f of joint 3."""
        f1, f2, f3 = f
        rho2 = f1 * f1 + f2 * f2
        if rho2 <= SINGULAR:                     # wrist centre on axis 2: θ2 is free
            if self.case == "quartic":
                return []
            psi2s = [seed_psi[1]]
        elif self.case == "a1=0":
            # sα1 (s2 f1 + c2 f2) = z − cα1 (f3 + d2), i.e. sα1 ρ sin(ψ2 + β) with β = atan2(f2, f1)
            beta = math.atan2(f2, f1)
            psi2s = [p - beta for p in _cos_sin_solutions(
                0.0, self.sa1 * math.sqrt(rho2), z - self.ca1 * (f3 + self.d2))]
        elif self.case == "sin(alpha1)=0":
            # 2 a1 (c2 f1 − s2 f2) = r − k3, i.e. 2 a1 ρ cos(ψ2 + β)
            beta = math.atan2(f2, f1)
            k3 = rho2 + (f3 + self.d2) ** 2 + self.a1 ** 2
            psi2s = [p - beta for p in _cos_sin_solutions(2.0 * self.a1 * math.sqrt(rho2), 0.0, r - k3)]
        else:
            # both equations: [f1 −f2; f2 f1] [c2; s2] = [R; Z]
            k3 = rho2 + (f3 + self.d2) ** 2 + self.a1 ** 2
            R = (r - k3) / (2.0 * self.a1)
            Z = (z - self.ca1 * (f3 + self.d2)) / self.sa1
            psi2s = [math.atan2(f1 * Z - f2 * R, f1 * R + f2 * Z)]
        out = []
        a1, ca1, sa1f3d2 = self.a1, self.ca1, self.sa1 * (f3 + self.d2)
        for psi2 in psi2s:
            c2, s2 = math.cos(psi2), math.sin(psi2)
            g1 = c2 * f1 - s2 * f2 + a1
            g2 = ca1 * (s2 * f1 + c2 * f2) - sa1f3d2
            if g1 * g1 + g2 * g2 <= SINGULAR and px * px + py * py <= SINGULAR:
                out.append((seed_psi[0], psi2, c2, s2))          # wrist centre on axis 1
            else:
                out.append((math.atan2(py, px) - math.atan2(g2, g1), psi2, c2, s2))
        return out

    # ---- the two subproblems ---------------------------------------------------------------
    def position_solutions(self, B_N_T, seed):
        """F16, joints 1–3: (goal, [(q1, q2, q3, c1, s1, c2, s2, c3, s3), ...]).

        `seed`: a list of n floats. `goal` carries the columns x6, z6 of ^0_6T (canonical
        frames) for :meth:`wrist_solutions`; the q's are joint values of the model (not yet
        wrapped).
        """
        T = (B_N_T if self.plain else self.prefix_inv @ B_N_T @ self.suffix_inv).tolist()   # ^0_6 T
        (ex, _, zx, px), (ey, _, zy, py), (ez, _, zz, pz) = T[0], T[1], T[2]
        d6 = self.d6
        px, py, pz = px - d6 * zx, py - d6 * zy, pz - d6 * zz           # wrist centre ^0P_4ORG
        r = px * px + py * py + pz * pz
        off = self.offsets
        seed_psi = [v + o for v, o in zip(seed, off, strict=True)]
        goal = (ex, ey, ez, zx, zy, zz, seed_psi[3])
        if self.fast_a1_zero:
            return goal, self._positions_a1_zero(r, px, py, pz, seed_psi)
        cos, sin = math.cos, math.sin
        positions = []
        for psi3, w3 in self._joint3_candidates(r, pz):
            c3, s3 = cos(psi3), sin(psi3)
            q3 = w3 - self.ca3 * self.d4 - off[2] if self.prismatic3 else psi3 - off[2]
            for psi1, psi2, c2, s2 in self._shoulder(self._f(c3, s3, w3), r, pz, px, py, seed_psi):
                positions.append((psi1 - off[0], psi2 - off[1], q3, cos(psi1), sin(psi1), c2, s2, c3, s3))
        return goal, positions

    def _positions_a1_zero(self, r, px, py, pz, seed_psi):
        """position_solutions' loop for a1 = 0 and revolute joint 3 (the PUMA 560), inlined.

        The same expressions as :meth:`_joint3_candidates`, :meth:`_f` and :meth:`_shoulder`
        in the same order (so the same rounding), with the per-model constants cached.
        """
        cos, sin, atan2 = math.cos, math.sin, math.atan2
        off, a2, a3, d4sa3, ca2, sa2, sa2w, ca2w, d2, a1, ca1, sa1, rho3, phi3, C3 = self.position_constants
        # _cos_sin_solutions(kA, kB, r − C3) inlined (ρ = hypot(kA, kB) > 0, see fast_a1_zero):
        # r = k3(θ3) = kA c3 + kB s3 + C3
        kappa = (r - C3) / rho3
        if abs(kappa) > 1.0 + REACH_SLACK:
            return []
        kappa = max(-1.0, min(1.0, kappa))
        delta = math.acos(kappa)
        positions = []
        for psi3 in ((phi3 + delta, phi3 - delta) if delta > 0.0 else (phi3,)):
            c3, s3 = cos(psi3), sin(psi3)
            q3 = psi3 - off[2]
            u = a3 * s3 - d4sa3 * c3                                      # f = ^2_3T ^3P_4ORG
            f1, f2, f3 = a3 * c3 + d4sa3 * s3 + a2, ca2 * u - sa2w, sa2 * u + ca2w
            rho2 = f1 * f1 + f2 * f2
            if rho2 <= SINGULAR:                     # wrist centre on axis 2: θ2 is free
                psi2s = [seed_psi[1]]
            else:
                beta = atan2(f2, f1)
                psi2s = [p - beta for p in
                         _cos_sin_solutions(0.0, sa1 * math.sqrt(rho2), pz - ca1 * (f3 + d2))]
            sa1f3d2 = sa1 * (f3 + d2)
            for psi2 in psi2s:
                c2, s2 = cos(psi2), sin(psi2)
                g1 = c2 * f1 - s2 * f2 + a1                 # a1 is |a1| ≤ 1e-9, not always 0
                g2 = ca1 * (s2 * f1 + c2 * f2) - sa1f3d2
                if g1 * g1 + g2 * g2 <= SINGULAR and px * px + py * py <= SINGULAR:
                    psi1 = seed_psi[0]                   # wrist centre on axis 1
                else:
                    psi1 = atan2(py, px) - atan2(g2, g1)
                positions.append((psi1 - off[0], psi2 - off[1], q3, cos(psi1), sin(psi1), c2, s2, c3, s3))
        return positions

    def wrist_solutions(self, goal, position):
        """F16, joints 4–6 for one position solution: [(q4, q5, q6), ...] (the two wrist flips).

        With W = Rx(α3)ᵀ ^3_0R ^0_6R = Rz(ψ4) Rx(α4) Rz(ψ5) Rx(α5) Rz(ψ6) and its columns
        x = e, z = w: for u = Rx(α4) Rz(ψ5) Rx(α5) ẑ, w_z = u_z gives cos ψ5, |w_xy| = |u_xy|
        gives ±sin ψ5 (the flips), ψ4 = atan2(w_y, w_x) − atan2(u_y, u_x), and ψ6 from e.
        """
        ex, ey, ez, zx, zy, zz, seed_psi4 = goal
        _, _, _, c1, s1, c2, s2, c3, s3 = position
        (ca1, sa1, ca2, sa2, ca3, sa3, ca4, sa4, ca5, sa5,
         ca4ca5, sa4sa5, ca4sa5, sa4ca5, off) = self.wrist_constants
        cos, sin, atan2 = math.cos, math.sin, math.atan2
        # e = Rx(−α3) Rz(−ψ3) Rx(−α2) Rz(−ψ2) Rx(−α1) Rz(−ψ1) x6, and w likewise from z6
        x, y, z = c1 * ex + s1 * ey, c1 * ey - s1 * ex, ez
        y, z = ca1 * y + sa1 * z, ca1 * z - sa1 * y
        x, y = c2 * x + s2 * y, c2 * y - s2 * x
        y, z = ca2 * y + sa2 * z, ca2 * z - sa2 * y
        x, y = c3 * x + s3 * y, c3 * y - s3 * x
        e0, e1, e2 = x, ca3 * y + sa3 * z, ca3 * z - sa3 * y
        x, y, z = c1 * zx + s1 * zy, c1 * zy - s1 * zx, zz
        y, z = ca1 * y + sa1 * z, ca1 * z - sa1 * y
        x, y = c2 * x + s2 * y, c2 * y - s2 * x
        y, z = ca2 * y + sa2 * z, ca2 * z - sa2 * y
        wx, y = c3 * x + s3 * y, c3 * y - s3 * x
        wy, wz = ca3 * y + sa3 * z, ca3 * z - sa3 * y
        c5 = (ca4ca5 - wz) / sa4sa5
        if c5 > 1.0 or c5 < -1.0:
            if abs(c5) > 1.0 + REACH_SLACK:
                return []
            c5 = max(-1.0, min(1.0, c5))
        uy = -(ca4sa5 * c5 + sa4ca5)
        ux = math.sqrt(max(wx * wx + wy * wy - uy * uy, 0.0))
        w_angle = atan2(wy, wx)
        out = []
        for ux_branch in ((ux, -ux) if ux > 0.0 else (ux,)):
            psi5 = atan2(ux_branch / sa5, c5)
            if ux_branch * ux_branch + uy * uy > SINGULAR:
                psi4 = w_angle - atan2(uy, ux_branch)
            else:
                psi4 = seed_psi4                             # axes 4 and 6 aligned: only ψ4 + ψ6 matters
            # ψ6 from e: Rx(−α5) Rz(−ψ5) Rx(−α4) Rz(−ψ4) e = [cos ψ6, sin ψ6, 0]
            c, s = cos(psi4), sin(psi4)
            x, y = c * e0 + s * e1, c * e1 - s * e0
            y, z = ca4 * y + sa4 * e2, ca4 * e2 - sa4 * y
            c, s = cos(psi5), sin(psi5)
            x, y = c * x + s * y, c * y - s * x
            out.append((psi4 - off[3], psi5 - off[4], atan2(ca5 * y + sa5 * z, x) - off[5]))
        return out

    def solve(self, B_N_T, seed):
        """F16. All solutions (list of 6-element lists of joint values) placing {N} at B_N_T.

        The values are not yet wrapped into the joint limits nor checked by FK.
        """
        goal, positions = self.position_solutions(B_N_T, [float(v) for v in seed])
        return [[p[0], p[1], p[2], *wrist] for p in positions for wrist in self.wrist_solutions(goal, p)]


def pieper_solver(model):
    """(PieperSolver, None) when `model` has Pieper's geometry, else (None, reason).

    Checked on the constant geometry, which settles it for every q: six joints, 1, 2, 4, 5, 6
    revolute (3 revolute or prismatic); axes 4 and 5 meet (a4 = 0, not parallel), axes 5 and 6
    meet (a5 = 0, not parallel) in the same point (d5 = 0); axes 1 and 2 distinct.

    >>> from arm_kinematics import RobotModel
    >>> m = RobotModel.from_yaml("config/robots/puma560.yaml")
    >>> solver, why = pieper_solver(m)
    >>> solver.case, len(solver.solve(m.fk([0.1, -0.5, -1.0, 0.3, 0.6, 0.2], "wrist"), [0.0] * 6))
    ('a1=0', 8)
    >>> pieper_solver(RobotModel.from_yaml("config/robots/ur5.yaml"))[1]
    'axes 4, 5, 6 do not meet in one point (d5 = 0.09465 m)'
    """
    if model.n != 6:
        return None, f"Pieper's method needs 6 joints, {model.name} has {model.n}"
    if not all(model.is_revolute[[0, 1, 3, 4, 5]]):
        return None, "Pieper's method here needs joints 1, 2, 4, 5, 6 revolute"
    chain = modified_dh_chain(model)
    al, a, d = chain.alpha, chain.a, chain.d
    if abs(a[4]) > LENGTH_TOLERANCE or abs(math.sin(al[4])) <= SINE_TOLERANCE:
        return None, f"axes 4 and 5 do not intersect (a4 = {a[4]:.6g} m, alpha4 = {al[4]:.6g} rad)"
    if abs(a[5]) > LENGTH_TOLERANCE or abs(math.sin(al[5])) <= SINE_TOLERANCE:
        return None, f"axes 5 and 6 do not intersect (a5 = {a[5]:.6g} m, alpha5 = {al[5]:.6g} rad)"
    if abs(d[4]) > LENGTH_TOLERANCE:
        return None, f"axes 4, 5, 6 do not meet in one point (d5 = {d[4]:.6g} m)"
    if abs(a[1]) <= LENGTH_TOLERANCE and abs(math.sin(al[1])) <= SINE_TOLERANCE:
        return None, "axes 1 and 2 coincide"
    solver = PieperSolver(model, chain)
    if solver.case == "a1=0" and not solver.prismatic3 and math.hypot(solver.kA, solver.kB) == 0.0:
        return None, "the wrist-centre distance does not depend on joint 3"
    return solver, None
