// What solve_ik does around a closed form, compiled: the goal check (goals.check_transform),
// the reach ball (reach.beyond_reach), moving candidates into the joint limits by +-2pi
// (chain.wrap_into_limits), the FK check (a second formulation: the product of exponentials
// ^B_N T(q) = e^[S1]q1 ... e^[S6]q6 M from the axes h_i through p_i at q = 0, parallel._poe) and
// the pose errors (goals.pose_errors). Same expressions as the Python, in the same order.
#pragma once
#include <cmath>

#include "analytic_ik_math.hpp"

namespace analytic_ik {

constexpr double TWO_PI = 2.0 * M_PI;

// Python's float modulo for m > 0: the result has the sign of m (floatobject.c float_rem).
// x in [0, m) is its own remainder (fmod returns it unchanged): no fmod call then.
inline double py_mod(double x, double m) {
    if (x >= 0.0 && x < m) return x;
    double r = std::fmod(x, m);
    if (r != 0.0) {
        if (r < 0.0) r += m;
    } else {
        r = 0.0;
    }
    return r;
}

enum LimitKind { PRISMATIC = 0, REVOLUTE = 1, REVOLUTE_TURNS = 2, REVOLUTE_UNBOUNDED = 3 };

struct Chain {
    int n = 6;
    bool revolute[6];
    int kind[6];
    double lower[6], upper[6], slack = 1e-9, rotation_atol = 1e-9;
    Vec3 h[6], p[6];
    double M[16];

    // chain.wrap_into_limits for one candidate: false when a joint cannot be moved inside.
    bool wrap(const double* candidate, const double* seed, double* wrapped, double* distance) const {
        double total = 0.0;
        for (int i = 0; i < n; ++i) {
            double v = candidate[i], s = seed[i], lo = lower[i], hi = upper[i];
            double lo_out = lo - slack, hi_out = hi + slack;
            if (kind[i] == REVOLUTE) {
                v = lo + py_mod(v - lo, TWO_PI);                  // [lo, lo + 2pi)
                if (v > hi_out) v -= TWO_PI;
            } else if (kind[i] == REVOLUTE_TURNS) {               // more turns fit: nearest the seed
                v = lo + py_mod(v - lo, TWO_PI);
                if (v > hi_out)
                    v -= TWO_PI;
                else
                    while (v + TWO_PI <= hi_out && std::fabs(v + TWO_PI - s) < std::fabs(v - s)) v += TWO_PI;
            } else if (kind[i] == REVOLUTE_UNBOUNDED) {
                v = s + py_mod(v - s + M_PI, TWO_PI) - M_PI;      // the turn nearest the seed
                if (lo <= v && v <= hi) {
                    wrapped[i] = v;
                    total += (v - s) * (v - s);
                    continue;
                }
                v += v < lo ? TWO_PI : -TWO_PI;                   // one-sided limit: the next turn in
            }
            if (v < lo) {
                if (v < lo_out) return false;
                v = lo;
            } else if (v > hi) {
                if (v > hi_out) return false;
                v = hi;
            }
            wrapped[i] = v;
            total += (v - s) * (v - s);
        }
        *distance = total;
        return true;
    }

    // The product of exponentials (a second formulation of the FK, not the DH product):
    // ^B_N T(q) = e^[S_1]q_1 ... e^[S_n]q_n M. Partial products are kept per depth, P[d] = the
    // first d factors as (R row-major, t), so that candidates sharing joints 1..d share them:
    // fk_from(q, d, P) computes P[d+1..n] from P[d].
    void fk_from(const double* q, int depth, double P[][12]) const {
        for (int i = depth; i < n; ++i) {
            double E[9], e[3];
            const Vec3 &k = h[i], &o = p[i];
            if (revolute[i]) {                                // rot(k, q), and (I - rot) o
                double c = std::cos(q[i]), s = std::sin(q[i]), v = 1.0 - c;
                E[0] = c + k.x * k.x * v;       E[1] = k.x * k.y * v - k.z * s; E[2] = k.x * k.z * v + k.y * s;
                E[3] = k.y * k.x * v + k.z * s; E[4] = c + k.y * k.y * v;       E[5] = k.y * k.z * v - k.x * s;
                E[6] = k.z * k.x * v - k.y * s; E[7] = k.z * k.y * v + k.x * s; E[8] = c + k.z * k.z * v;
                e[0] = o.x - (E[0] * o.x + E[1] * o.y + E[2] * o.z);
                e[1] = o.y - (E[3] * o.x + E[4] * o.y + E[5] * o.z);
                e[2] = o.z - (E[6] * o.x + E[7] * o.y + E[8] * o.z);
            } else {                                          // a translation q along k
                E[0] = E[4] = E[8] = 1.0;
                E[1] = E[2] = E[3] = E[5] = E[6] = E[7] = 0.0;
                e[0] = k.x * q[i]; e[1] = k.y * q[i]; e[2] = k.z * q[i];
            }
            const double* R = P[i];
            double* out = P[i + 1];
            for (int a = 0; a < 3; ++a) {
                out[9 + a] = R[9 + a] + R[3 * a] * e[0] + R[3 * a + 1] * e[1] + R[3 * a + 2] * e[2];
                for (int b = 0; b < 3; ++b)
                    out[3 * a + b] = R[3 * a] * E[b] + R[3 * a + 1] * E[3 + b] + R[3 * a + 2] * E[6 + b];
            }
        }
    }

    static void identity_partial(double P0[12]) {
        static const double I[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
        for (int a = 0; a < 12; ++a) P0[a] = I[a];
    }

    // ^B_N T (row-major 4x4) from the full product P[n]: P[n] M.
    void finish(const double Pn[12], double T[16]) const {
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < 4; ++b)
                T[4 * a + b] = Pn[3 * a] * M[b] + Pn[3 * a + 1] * M[4 + b] + Pn[3 * a + 2] * M[8 + b];
            T[4 * a + 3] += Pn[9 + a];
        }
        T[12] = T[13] = T[14] = 0.0;
        T[15] = 1.0;
    }

    void fk(const double* q, double T[16]) const {
        double P[7][12];
        identity_partial(P[0]);
        fk_from(q, 0, P);
        finish(P[n], T);
    }

    // goals.check_transform's criteria: finite, bottom row [0 0 0 1], orthonormal, det > 0.
    bool valid_transform(const double T[16]) const {
        double sum = 0.0;
        for (int i = 0; i < 12; ++i) sum += T[i];
        if (!std::isfinite(sum)) return false;
        if (!(T[12] == 0.0 && T[13] == 0.0 && T[14] == 0.0 && T[15] == 1.0)) return false;
        double r00 = T[0], r01 = T[1], r02 = T[2], r10 = T[4], r11 = T[5], r12 = T[6];
        double r20 = T[8], r21 = T[9], r22 = T[10];
        double worst = std::fmax(
            std::fmax(std::fmax(std::fabs(r00 * r00 + r10 * r10 + r20 * r20 - 1.0),
                                std::fabs(r01 * r01 + r11 * r11 + r21 * r21 - 1.0)),
                      std::fmax(std::fabs(r02 * r02 + r12 * r12 + r22 * r22 - 1.0),
                                std::fabs(r00 * r01 + r10 * r11 + r20 * r21))),
            std::fmax(std::fabs(r00 * r02 + r10 * r12 + r20 * r22), std::fabs(r01 * r02 + r11 * r12 + r21 * r22)));
        if (!(worst <= rotation_atol)) return false;
        double det = r00 * (r11 * r22 - r12 * r21) - r01 * (r10 * r22 - r12 * r20) + r02 * (r10 * r21 - r11 * r20);
        return !(det < 0.0);
    }
};

// A B for row-major 4x4 homogeneous transforms.
inline void compose(const double A[16], const double B[16], double out[16]) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            out[4 * i + j] = A[4 * i] * B[j] + A[4 * i + 1] * B[4 + j] + A[4 * i + 2] * B[8 + j] +
                             A[4 * i + 3] * B[12 + j];
}

// goals.pose_errors: (|p - p_goal|, angle of R^T R_goal) for row-major 4x4 transforms.
inline void pose_errors(const double* A, const double* B, double* position, double* orientation) {
    double trace = A[0] * B[0] + A[4] * B[4] + A[8] * B[8] + A[1] * B[1] + A[5] * B[5] + A[9] * B[9] +
                   A[2] * B[2] + A[6] * B[6] + A[10] * B[10];
    double sx = (A[1] * B[2] + A[5] * B[6] + A[9] * B[10]) - (A[2] * B[1] + A[6] * B[5] + A[10] * B[9]);
    double sy = (A[2] * B[0] + A[6] * B[4] + A[10] * B[8]) - (A[0] * B[2] + A[4] * B[6] + A[8] * B[10]);
    double sz = (A[0] * B[1] + A[4] * B[5] + A[8] * B[9]) - (A[1] * B[0] + A[5] * B[4] + A[9] * B[8]);
    double dx = A[3] - B[3], dy = A[7] - B[7], dz = A[11] - B[11];
    *position = std::sqrt(dx * dx + dy * dy + dz * dz);
    *orientation = std::atan2(0.5 * std::sqrt(sx * sx + sy * sy + sz * sz), 0.5 * (trace - 1.0));
}

}  // namespace analytic_ik
