// Subproblem decomposition for 6R arms with three consecutive parallel axes (the UR family):
// a compiled port of arm_kinematics/ik/parallel.py (ParallelAxesSolver).
//
// The constants are those ParallelAxesSolver derives in the "h frame" ({B} turned so that the
// parallel axes are z), read from the Python object once per model; solve, _q1_q5 and _planar
// are followed expression by expression. The derivation is in parallel.py's docstrings.
#pragma once
#include <cmath>

#include "analytic_ik_math.hpp"

namespace analytic_ik {

constexpr double PARALLEL_SINGULAR = 1e-18;      // parallel.SINGULAR

struct ParallelAxes {
    bool reversed = false;
    int rank = 1;
    double C[9], RM_C[9], B_inverse[4];
    Vec3 h[6], p1, p12, p23, p34, p45, p56, p6N, ea, eb, ec;
    double sigma3, sigma4, d_position, c5_position, c5_rotation;
    double u_null[2], u_other[2], B_other[2], sp3[3];

    // Subproblem 1: the angle turning p onto q about k (fallback when p or q lies along k).
    static double sp1(const Vec3& k, const Vec3& p, const Vec3& q, double fallback) {
        double kp = dot(k, p), kq = dot(k, q);
        Vec3 pp{p.x - kp * k.x, p.y - kp * k.y, p.z - kp * k.z};
        Vec3 qq{q.x - kq * k.x, q.y - kq * k.y, q.z - kq * k.z};
        if (dot(pp, pp) < PARALLEL_SINGULAR || dot(qq, qq) < PARALLEL_SINGULAR) return fallback;
        return std::atan2(dot(k, cross(pp, qq)), dot(pp, qq));
    }

    // (q1, q5) pairs from the position and orientation equations along h (_q1_q5).
    int q1_q5(const Vec3& vp, const Vec3& vr, double out[][2]) const {
        double A00 = dot(vp, ea), A01 = dot(vp, eb), A10 = dot(vr, ea), A11 = dot(vr, eb);
        double r0 = d_position + c5_position - dot(vp, ec), r1 = c5_rotation - dot(vr, ec);
        int count = 0;
        if (rank == 1) {
            double alpha = u_null[0] * A00 + u_null[1] * A10;
            double beta = u_null[0] * A01 + u_null[1] * A11;
            double gamma = u_null[0] * r0 + u_null[1] * r1, q1s[2], q5s[2];
            int n1 = cos_sin_solutions(alpha, beta, gamma, q1s);
            for (int i = 0; i < n1; ++i) {
                double c1 = std::cos(q1s[i]), s1 = std::sin(q1s[i]);
                double g = (u_other[0] * (r0 - A00 * c1 - A01 * s1) + u_other[1] * (r1 - A10 * c1 - A11 * s1));
                int n5 = cos_sin_solutions(B_other[0], B_other[1], g, q5s);
                for (int j = 0; j < n5; ++j, ++count) {
                    out[count][0] = q1s[i];
                    out[count][1] = q5s[j];
                }
            }
            return count;
        }
        // rank 2: x5 = Bi (r - A x1), |x5|^2 = 1: a quartic in tan(q1/2) (subproblem 6)
        const double* Bi = B_inverse;
        double G00 = Bi[0] * Bi[0] + Bi[2] * Bi[2], G01 = Bi[0] * Bi[1] + Bi[2] * Bi[3];
        double G11 = Bi[1] * Bi[1] + Bi[3] * Bi[3];
        double GA00 = G00 * A00 + G01 * A10, GA01 = G00 * A01 + G01 * A11;   // G A
        double GA10 = G01 * A00 + G11 * A10, GA11 = G01 * A01 + G11 * A11;
        double P00 = A00 * GA00 + A10 * GA10, P01 = A00 * GA01 + A10 * GA11;
        double P11 = A01 * GA01 + A11 * GA11;
        double Gr0 = G00 * r0 + G01 * r1, Gr1 = G01 * r0 + G11 * r1;
        double f0 = A00 * Gr0 + A10 * Gr1, f1 = A01 * Gr0 + A11 * Gr1;
        double k = (r0 * Gr0 + r1 * Gr1) - 1.0;
        double poly[5] = {P00 + 2.0 * f0 + k, -4.0 * P01 - 4.0 * f1, -2.0 * P00 + 4.0 * P11 + 2.0 * k,
                          4.0 * P01 - 4.0 * f1, P00 - 2.0 * f0 + k};
        double t[MAX_DEGREE], q1s[MAX_DEGREE + 1];
        int n1 = real_roots(poly, 5, t);
        for (int i = 0; i < n1; ++i) q1s[i] = 2.0 * std::atan(t[i]);
        if (std::fabs(P00 + 2.0 * f0 + k) < 1e-12) q1s[n1++] = M_PI;   // q1 = pi is a root
        for (int i = 0; i < n1; ++i, ++count) {
            double c1 = std::cos(q1s[i]), s1 = std::sin(q1s[i]);
            double y0 = r0 - (A00 * c1 + A01 * s1), y1 = r1 - (A10 * c1 + A11 * s1);
            out[count][0] = q1s[i];
            out[count][1] = std::atan2(Bi[2] * y0 + Bi[3] * y1, Bi[0] * y0 + Bi[1] * y1);
        }
        return count;
    }

    // Subproblems 3 and 1 in the plane normal to h (_planar): (q2, q3) pairs.
    int planar(double dx, double dy, const double seed[6], double out[2][2]) const {
        double phis[2];
        int count = cos_sin_solutions(sp3[0], sp3[1], 0.5 * (dx * dx + dy * dy) - sp3[2], phis);
        for (int i = 0; i < count; ++i) {
            double c = std::cos(phis[i]), s = std::sin(phis[i]);
            double vx = p23.x + c * p34.x - s * p34.y, vy = p23.y + s * p34.x + c * p34.y;
            if (vx * vx + vy * vy < PARALLEL_SINGULAR || dx * dx + dy * dy < PARALLEL_SINGULAR)
                out[i][0] = seed[1];                       // the wrist point on axis 2
            else
                out[i][0] = std::atan2(vx * dy - vy * dx, vx * dx + vy * dy);
            out[i][1] = sigma3 * phis[i];
        }
        return count;
    }

    // F16: every solution placing {N} at B_N_T (row-major 4x4); seed: 6 joint values.
    int solve(const double B_N_T[16], const double seed_in[6], double out[][6]) const {
        double Rg[9], pg[3], seed[6];
        const double* T = B_N_T;
        if (reversed) {                                   // the chain read backwards: T^-1, q -> -q
            for (int i = 0; i < 6; ++i) seed[i] = -seed_in[5 - i];
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) Rg[3 * i + j] = T[4 * j + i];
            for (int i = 0; i < 3; ++i) pg[i] = -(Rg[3 * i] * T[3] + Rg[3 * i + 1] * T[7] + Rg[3 * i + 2] * T[11]);
        } else {
            for (int i = 0; i < 6; ++i) seed[i] = seed_in[i];
            for (int i = 0; i < 3; ++i) {
                for (int j = 0; j < 3; ++j) Rg[3 * i + j] = T[4 * i + j];
                pg[i] = T[4 * i + 3];
            }
        }
        double CR[9], R06[9];                             // R_1 ... R_6 in the h frame
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                CR[3 * i + j] = C[3 * i] * Rg[j] + C[3 * i + 1] * Rg[3 + j] + C[3 * i + 2] * Rg[6 + j];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                R06[3 * i + j] = CR[3 * i] * RM_C[j] + CR[3 * i + 1] * RM_C[3 + j] + CR[3 * i + 2] * RM_C[6 + j];
        Vec3 p = matvec(C, Vec3{pg[0], pg[1], pg[2]});
        Vec3 r6 = matvec(R06, p6N);
        Vec3 p16{p.x - p1.x - r6.x, p.y - p1.y - r6.y, p.z - p1.z - r6.z};
        const Vec3 &h1 = h[0], &h5 = h[4], &h6 = h[5], zhat{0.0, 0.0, 1.0}, xhat{1.0, 0.0, 0.0};
        double pairs[MAX_CANDIDATES][2], planars[2][2];
        int npairs = q1_q5(p16, matvec(R06, h6), pairs), count = 0;
        double last_q1 = NAN, c1 = 0.0, s1 = 0.0;
        Vec3 R06t_R1h{}, local{};
        for (int i = 0; i < npairs; ++i) {
            double q1 = pairs[i][0], q5 = pairs[i][1];
            if (!(q1 == last_q1)) {                       // what depends on q1 only
                last_q1 = q1;
                c1 = std::cos(q1);
                s1 = std::sin(q1);
                R06t_R1h = tmatvec(R06, rotate(h1, c1, s1, zhat));
                local = rotate(h1, c1, -s1, p16);
            }
            double c5 = std::cos(q5), s5 = std::sin(q5);
            double q6 = sp1(h6, R06t_R1h, rotate(h5, c5, -s5, zhat), seed[5]);
            double c6 = std::cos(q6), s6 = std::sin(q6);
            // R_234 = R_1^T R_06 R_6^T R_5^T turns about z by q2 + s3 q3 + s4 q4: its first column
            Vec3 y = rotate(h6, c6, -s6, rotate(h5, c5, -s5, xhat));
            y = rotate(h1, c1, -s1, matvec(R06, y));
            double phi234 = std::atan2(y.y, y.x), c234 = std::cos(phi234), s234 = std::sin(phi234);
            Vec3 t = rotate(h5, c5, s5, p56);
            double tx = p45.x + t.x, ty = p45.y + t.y;
            double dx = local.x - p12.x - (c234 * tx - s234 * ty);
            double dy = local.y - p12.y - (s234 * tx + c234 * ty);
            int np = planar(dx, dy, seed, planars);
            for (int j = 0; j < np && count < MAX_CANDIDATES; ++j, ++count) {
                double q2 = planars[j][0], q3 = planars[j][1];
                double q[6] = {q1, q2, q3, sigma4 * (phi234 - q2 - sigma3 * q3), q5, q6};
                for (int k = 0; k < 6; ++k) out[count][k] = reversed ? -q[5 - k] : q[k];
            }
        }
        return count;
    }
};

}  // namespace analytic_ik
