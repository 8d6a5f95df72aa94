// Pieper's closed form (F15, F16): a compiled port of arm_kinematics/ik/pieper.py.
//
// The constants are those PieperSolver derives from the canonical modified-DH chain (read from
// the Python object once per model); the expressions follow position_solutions,
// _joint3_candidates, _quartic_revolute, _shoulder and wrist_solutions in the same order. The
// derivation is in pieper.py's docstrings; the comments here only map the code onto it.
#pragma once
#include <cmath>

#include "analytic_ik_math.hpp"

namespace analytic_ik {

constexpr double PIEPER_SINGULAR = 1e-24;        // pieper.SINGULAR
constexpr double PIEPER_SINE_TOLERANCE = 1e-9;   // pieper.SINE_TOLERANCE

enum PieperCase { A1_ZERO = 0, SIN_ALPHA1_ZERO = 1, QUARTIC = 2 };

struct Pieper {
    int pieper_case = A1_ZERO;
    bool prismatic3 = false, plain = true;
    double prefix_inv[16], suffix_inv[16], off[6];
    double ca1, sa1, ca2, sa2, ca3, sa3, ca4, sa4, ca5, sa5;
    double a1, a2, a3, d2, d4, d6, theta3, d3;
    double kA, kB, k_const, d4sa3, ca4ca5, sa4sa5, ca4sa5, sa4ca5;

    struct Position {
        double q1, q2, q3, c1, s1, c2, s2, c3, s3;
    };

    // f = ^2_3T ^3P_4ORG from cos, sin of psi3 and w = d4 ca3 + d3 (PieperSolver._f).
    void f_of(double c3, double s3, double w, double f[3]) const {
        double u = a3 * s3 - d4sa3 * c3;
        f[0] = a3 * c3 + d4sa3 * s3 + a2;
        f[1] = ca2 * u - sa2 * w;
        f[2] = sa2 * u + ca2 * w;
    }

    // F15: the general case as a quartic in u3 = tan(psi3/2), plus psi3 = pi.
    int quartic_revolute(double r, double z, double w, double out[]) const {
        double C = k_const + w * w + 2.0 * d2 * ca2 * w;
        auto affine = [](double k0, double kc, double ks, double* N) {
            N[0] = k0 - kc;
            N[1] = 2.0 * ks;
            N[2] = k0 + kc;
        };
        double Nr[3], Nz[3], Nf1[3], Nf2[3], sq[4][5];
        affine(r - C, -kA, -kB, Nr);
        double cz = z - ca1 * (d2 + ca2 * w);
        affine(cz, ca1 * sa2 * d4sa3, -ca1 * sa2 * a3, Nz);
        affine(a2, a3, d4sa3, Nf1);
        affine(-sa2 * w, -ca2 * d4sa3, ca2 * a3, Nf2);
        polymul(Nr, 3, Nr, 3, sq[0]);
        polymul(Nz, 3, Nz, 3, sq[1]);
        polymul(Nf1, 3, Nf1, 3, sq[2]);
        polymul(Nf2, 3, Nf2, 3, sq[3]);
        double poly[5], scale = 0.0, four_a1_sq = 4.0 * (a1 * a1), sa1_sq = sa1 * sa1;
        for (int i = 0; i < 5; ++i) {
            poly[i] = sq[0][i] / four_a1_sq + sq[1][i] / sa1_sq - sq[2][i] - sq[3][i];
            scale = std::fmax(scale, std::fabs(poly[i]));
        }
        if (scale == 0.0) return 0;
        double u[MAX_DEGREE];
        int count = real_roots(poly, 5, u);
        for (int i = 0; i < count; ++i) out[i] = 2.0 * std::atan(u[i]);
        if (std::fabs(poly[0]) <= 1e-9 * scale) out[count++] = M_PI;   // a root near u = inf
        return count;
    }

    // (psi3, w) pairs solving the joint-3 equation of the case (_joint3_candidates).
    int joint3_candidates(double r, double z, double psi3[], double w3[]) const {
        double ca3d4 = ca3 * d4, roots[MAX_DEGREE + 1];
        int count = 0;
        if (!prismatic3) {
            double w = ca3d4 + d3;
            if (pieper_case == A1_ZERO) {
                double C3 = k_const + w * w + 2.0 * d2 * ca2 * w;
                count = cos_sin_solutions(kA, kB, r - C3, roots);
            } else if (pieper_case == SIN_ALPHA1_ZERO) {
                double K = z * ca1 - d2 - ca2 * w;
                count = cos_sin_solutions(-sa2 * d4 * sa3, sa2 * a3, K, roots);
            } else {
                count = quartic_revolute(r, z, w, roots);
            }
            for (int i = 0; i < count; ++i) {
                psi3[i] = roots[i];
                w3[i] = w;
            }
            return count;
        }
        double t = theta3, c3 = std::cos(t), s3 = std::sin(t);
        double u = a3 * s3 - d4 * sa3 * c3;
        double K0 = k_const + kA * c3 + kB * s3;
        if (pieper_case == A1_ZERO) {                     // w^2 + 2 b w + K0 - r = 0
            double b = d2 * ca2, disc = b * b - K0 + r;
            if (disc < -REACH_SLACK * std::fmax(1.0, r)) return 0;
            double root = std::sqrt(std::fmax(disc, 0.0));
            psi3[0] = psi3[1] = t;
            if (root > 0.0) {
                w3[0] = -b + root;
                w3[1] = -b - root;
                return 2;
            }
            w3[0] = -b;
            return 1;
        }
        if (pieper_case == SIN_ALPHA1_ZERO) {
            if (std::fabs(ca2) <= PIEPER_SINE_TOLERANCE) return 0;
            psi3[0] = t;
            w3[0] = (z * ca1 - d2 - sa2 * u) / ca2;
            return 1;
        }
        // ((r - k3)/2a1)^2 + ((z - k4)/sa1)^2 - f1^2 - f2^2 = 0 as a quartic in w
        double f1 = a3 * c3 + d4 * sa3 * s3 + a2;
        double rk[3] = {-1.0, -2.0 * d2 * ca2, r - K0};
        double zk[2] = {-ca1 * ca2, z - ca1 * (d2 + sa2 * u)};
        double f2[2] = {-sa2, ca2 * u};
        double rr[5], zz[3], ff[3];
        polymul(rk, 3, rk, 3, rr);
        polymul(zk, 2, zk, 2, zz);
        polymul(f2, 2, f2, 2, ff);
        double four_a1_sq = 4.0 * (a1 * a1), sa1_sq = sa1 * sa1, poly[5];
        for (int i = 0; i < 5; ++i) {
            double zi = i >= 2 ? zz[i - 2] / sa1_sq : 0.0, fi = i >= 2 ? ff[i - 2] : 0.0;
            poly[i] = rr[i] / four_a1_sq + zi - fi - (i == 4 ? f1 * f1 : 0.0);
        }
        count = real_roots(poly, 5, roots);
        for (int i = 0; i < count; ++i) {
            psi3[i] = t;
            w3[i] = roots[i];
        }
        return count;
    }

    // (psi1, psi2, cos psi2, sin psi2) putting the wrist centre at p for one f (_shoulder).
    int shoulder(const double f[3], double r, double z, double px, double py, const double seed_psi[6],
                 double out[][4]) const {
        double f1 = f[0], f2 = f[1], f3 = f[2], rho2 = f1 * f1 + f2 * f2, psi2s[2];
        int count;
        if (rho2 <= PIEPER_SINGULAR) {                    // wrist centre on axis 2: psi2 is free
            if (pieper_case == QUARTIC) return 0;
            psi2s[0] = seed_psi[1];
            count = 1;
        } else if (pieper_case == A1_ZERO) {
            double beta = std::atan2(f2, f1);
            count = cos_sin_solutions(0.0, sa1 * std::sqrt(rho2), z - ca1 * (f3 + d2), psi2s);
            for (int i = 0; i < count; ++i) psi2s[i] -= beta;
        } else if (pieper_case == SIN_ALPHA1_ZERO) {
            double beta = std::atan2(f2, f1), e = f3 + d2;
            double k3 = rho2 + e * e + a1 * a1;
            count = cos_sin_solutions(2.0 * a1 * std::sqrt(rho2), 0.0, r - k3, psi2s);
            for (int i = 0; i < count; ++i) psi2s[i] -= beta;
        } else {
            double e = f3 + d2, k3 = rho2 + e * e + a1 * a1;
            double R = (r - k3) / (2.0 * a1), Z = (z - ca1 * (f3 + d2)) / sa1;
            psi2s[0] = std::atan2(f1 * Z - f2 * R, f1 * R + f2 * Z);
            count = 1;
        }
        double sa1f3d2 = sa1 * (f3 + d2);
        for (int i = 0; i < count; ++i) {
            double c2 = std::cos(psi2s[i]), s2 = std::sin(psi2s[i]);
            double g1 = c2 * f1 - s2 * f2 + a1;
            double g2 = ca1 * (s2 * f1 + c2 * f2) - sa1f3d2;
            if (g1 * g1 + g2 * g2 <= PIEPER_SINGULAR && px * px + py * py <= PIEPER_SINGULAR)
                out[i][0] = seed_psi[0];                  // wrist centre on axis 1
            else
                out[i][0] = std::atan2(py, px) - std::atan2(g2, g1);
            out[i][1] = psi2s[i];
            out[i][2] = c2;
            out[i][3] = s2;
        }
        return count;
    }

    // Joints 4-6 for one position solution: the two wrist flips (wrist_solutions).
    int wrist(const double goal[7], const Position& P, double out[2][3]) const {
        double ex = goal[0], ey = goal[1], ez = goal[2], zx = goal[3], zy = goal[4], zz = goal[5];
        double c1 = P.c1, s1 = P.s1, c2 = P.c2, s2 = P.s2, c3 = P.c3, s3 = P.s3, x, y, z, t;
        // e = Rx(-a3) Rz(-psi3) Rx(-a2) Rz(-psi2) Rx(-a1) Rz(-psi1) x6, and w likewise from z6
        x = c1 * ex + s1 * ey; y = c1 * ey - s1 * ex; z = ez;
        t = ca1 * y + sa1 * z; z = ca1 * z - sa1 * y; y = t;
        t = c2 * x + s2 * y; y = c2 * y - s2 * x; x = t;
        t = ca2 * y + sa2 * z; z = ca2 * z - sa2 * y; y = t;
        t = c3 * x + s3 * y; y = c3 * y - s3 * x; x = t;
        double e0 = x, e1 = ca3 * y + sa3 * z, e2 = ca3 * z - sa3 * y;
        x = c1 * zx + s1 * zy; y = c1 * zy - s1 * zx; z = zz;
        t = ca1 * y + sa1 * z; z = ca1 * z - sa1 * y; y = t;
        t = c2 * x + s2 * y; y = c2 * y - s2 * x; x = t;
        t = ca2 * y + sa2 * z; z = ca2 * z - sa2 * y; y = t;
        double wx = c3 * x + s3 * y;
        y = c3 * y - s3 * x;
        double wy = ca3 * y + sa3 * z, wz = ca3 * z - sa3 * y;
        double c5 = (ca4ca5 - wz) / sa4sa5;
        if (c5 > 1.0 || c5 < -1.0) {
            if (std::fabs(c5) > 1.0 + REACH_SLACK) return 0;
            c5 = std::fmax(-1.0, std::fmin(1.0, c5));
        }
        double uy = -(ca4sa5 * c5 + sa4ca5);
        double ux = std::sqrt(std::fmax(wx * wx + wy * wy - uy * uy, 0.0));
        double w_angle = std::atan2(wy, wx), branches[2] = {ux, -ux};
        int count = ux > 0.0 ? 2 : 1;
        for (int i = 0; i < count; ++i) {
            double ub = branches[i], psi5 = std::atan2(ub / sa5, c5), psi4;
            if (ub * ub + uy * uy > PIEPER_SINGULAR)
                psi4 = w_angle - std::atan2(uy, ub);
            else
                psi4 = goal[6];                           // axes 4 and 6 aligned: psi4 from the seed
            // psi6 from e: Rx(-a5) Rz(-psi5) Rx(-a4) Rz(-psi4) e = [cos psi6, sin psi6, 0]
            double c = std::cos(psi4), s = std::sin(psi4);
            x = c * e0 + s * e1; y = c * e1 - s * e0;
            t = ca4 * y + sa4 * e2; z = ca4 * e2 - sa4 * y; y = t;
            c = std::cos(psi5); s = std::sin(psi5);
            t = c * x + s * y; y = c * y - s * x; x = t;
            out[i][0] = psi4 - off[3];
            out[i][1] = psi5 - off[4];
            out[i][2] = std::atan2(ca5 * y + sa5 * z, x) - off[5];
        }
        return count;
    }

    // F16: every solution placing {N} at B_N_T (row-major 4x4); seed: 6 joint values.
    int solve(const double B_N_T[16], const double seed[6], double out[][6]) const {
        double T[16];
        if (plain) {
            for (int i = 0; i < 16; ++i) T[i] = B_N_T[i];
        } else {                                          // ^0_6 T = prefix^-1 B_N_T suffix^-1
            double A[16];
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j) {
                    double v = 0.0;
                    for (int k = 0; k < 4; ++k) v += prefix_inv[4 * i + k] * B_N_T[4 * k + j];
                    A[4 * i + j] = v;
                }
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j) {
                    double v = 0.0;
                    for (int k = 0; k < 4; ++k) v += A[4 * i + k] * suffix_inv[4 * k + j];
                    T[4 * i + j] = v;
                }
        }
        double zx = T[2], zy = T[6], zz = T[10];
        double px = T[3] - d6 * zx, py = T[7] - d6 * zy, pz = T[11] - d6 * zz;   // wrist centre
        double r = px * px + py * py + pz * pz, seed_psi[6];
        for (int i = 0; i < 6; ++i) seed_psi[i] = seed[i] + off[i];
        double goal[7] = {T[0], T[4], T[8], zx, zy, zz, seed_psi[3]};
        double psi3[MAX_DEGREE + 1], w3[MAX_DEGREE + 1], shoulders[2][4], wrists[2][3], f[3];
        int n3 = joint3_candidates(r, pz, psi3, w3), count = 0;
        for (int i = 0; i < n3; ++i) {
            double c3 = std::cos(psi3[i]), s3 = std::sin(psi3[i]);
            double q3 = prismatic3 ? w3[i] - ca3 * d4 - off[2] : psi3[i] - off[2];
            f_of(c3, s3, w3[i], f);
            int ns = shoulder(f, r, pz, px, py, seed_psi, shoulders);
            for (int j = 0; j < ns; ++j) {
                double psi1 = shoulders[j][0];
                Position P{psi1 - off[0], shoulders[j][1] - off[1], q3, std::cos(psi1), std::sin(psi1),
                           shoulders[j][2], shoulders[j][3], c3, s3};
                int nw = wrist(goal, P, wrists);
                for (int k = 0; k < nw && count < MAX_CANDIDATES; ++k, ++count) {
                    double* q = out[count];
                    q[0] = P.q1; q[1] = P.q2; q[2] = P.q3;
                    q[3] = wrists[k][0]; q[4] = wrists[k][1]; q[5] = wrists[k][2];
                }
            }
        }
        return count;
    }
};

}  // namespace analytic_ik
