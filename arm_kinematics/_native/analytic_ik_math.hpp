// Small numerics shared by the closed-form IK kernels (analytic_ik.cpp): 3-vectors, the
// equation A cos psi + B sin psi = K, and the real roots of a polynomial of degree <= 4.
//
// Ports of arm_kinematics/ik/pieper.py (_cos_sin_solutions, _polish_real_roots, np.roots) with
// the same expressions in the same order, so that the two formulations round alike.
#pragma once
#include <cmath>

namespace analytic_ik {

constexpr double REACH_SLACK = 1e-7;   // |cos| up to 1 + this is clipped (pieper.REACH_SLACK)
constexpr int MAX_CANDIDATES = 32;     // more than any closed form here produces (<= 10)

struct Vec3 {
    double x, y, z;
};
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// rot(k, q) v for a unit axis k and c = cos q, s = sin q (Rodrigues; parallel._rotate).
inline Vec3 rotate(const Vec3& k, double c, double s, const Vec3& v) {
    double w = (k.x * v.x + k.y * v.y + k.z * v.z) * (1.0 - c);
    return {v.x * c + (k.y * v.z - k.z * v.y) * s + k.x * w,
            v.y * c + (k.z * v.x - k.x * v.z) * s + k.y * w,
            v.z * c + (k.x * v.y - k.y * v.x) * s + k.z * w};
}

// Row-major 3x3 matrix times vector and transposed times vector.
inline Vec3 matvec(const double R[9], const Vec3& v) {
    return {R[0] * v.x + R[1] * v.y + R[2] * v.z, R[3] * v.x + R[4] * v.y + R[5] * v.z,
            R[6] * v.x + R[7] * v.y + R[8] * v.z};
}
inline Vec3 tmatvec(const double R[9], const Vec3& v) {
    return {R[0] * v.x + R[3] * v.y + R[6] * v.z, R[1] * v.x + R[4] * v.y + R[7] * v.z,
            R[2] * v.x + R[5] * v.y + R[8] * v.z};
}

// The angles psi with A cos psi + B sin psi = K: 0, 1 or 2 of them, written to out[].
inline int cos_sin_solutions(double A, double B, double K, double out[2]) {
    double rho = std::hypot(A, B);
    if (rho == 0.0) return 0;
    double kappa = K / rho;
    if (std::fabs(kappa) > 1.0 + REACH_SLACK) return 0;
    kappa = std::fmax(-1.0, std::fmin(1.0, kappa));
    double phi = std::atan2(B, A), delta = std::acos(kappa);
    if (delta > 0.0) {
        out[0] = phi + delta;
        out[1] = phi - delta;
        return 2;
    }
    out[0] = phi;
    return 1;
}

// ---- polynomial roots (np.roots: eigenvalues of the balanced companion matrix) ----------------
// The companion matrix is upper Hessenberg already; it is balanced (diagonal scaling by powers
// of 2, as LAPACK's dgebal) and its eigenvalues found by the shifted QR iteration for real
// Hessenberg matrices (Wilkinson & Reinsch's hqr). Matrices are 1-indexed, size n <= 4.
constexpr int MAX_DEGREE = 4;

inline void balance(double a[MAX_DEGREE + 1][MAX_DEGREE + 1], int n) {
    const double radix = 2.0, sqrdx = radix * radix;
    bool done = false;
    while (!done) {
        done = true;
        for (int i = 1; i <= n; ++i) {
            double r = 0.0, c = 0.0;
            for (int j = 1; j <= n; ++j)
                if (j != i) {
                    c += std::fabs(a[j][i]);
                    r += std::fabs(a[i][j]);
                }
            if (c != 0.0 && r != 0.0) {
                double g = r / radix, f = 1.0, s = c + r;
                while (c < g) {
                    f *= radix;
                    c *= sqrdx;
                }
                g = r * radix;
                while (c > g) {
                    f /= radix;
                    c /= sqrdx;
                }
                if ((c + r) / f < 0.95 * s) {
                    done = false;
                    g = 1.0 / f;
                    for (int j = 1; j <= n; ++j) a[i][j] *= g;
                    for (int j = 1; j <= n; ++j) a[j][i] *= f;
                }
            }
        }
    }
}

// Eigenvalues (wr + i wi, 1-indexed) of the upper Hessenberg a; false if QR did not converge.
inline bool hessenberg_eigenvalues(double a[MAX_DEGREE + 1][MAX_DEGREE + 1], int n, double wr[],
                                   double wi[]) {
    double anorm = 0.0, p = 0.0, q = 0.0, r = 0.0, s, t = 0.0, u, v, w, x, y, z;
    for (int i = 1; i <= n; ++i)
        for (int j = (i - 1 > 1 ? i - 1 : 1); j <= n; ++j) anorm += std::fabs(a[i][j]);
    int nn = n, l;
    while (nn >= 1) {
        int its = 0;
        do {
            for (l = nn; l >= 2; --l) {
                s = std::fabs(a[l - 1][l - 1]) + std::fabs(a[l][l]);
                if (s == 0.0) s = anorm;
                if (std::fabs(a[l][l - 1]) + s == s) {
                    a[l][l - 1] = 0.0;
                    break;
                }
            }
            x = a[nn][nn];
            if (l == nn) {                                   // one root found
                wr[nn] = x + t;
                wi[nn--] = 0.0;
            } else {
                y = a[nn - 1][nn - 1];
                w = a[nn][nn - 1] * a[nn - 1][nn];
                if (l == nn - 1) {                           // two roots found
                    p = 0.5 * (y - x);
                    q = p * p + w;
                    z = std::sqrt(std::fabs(q));
                    x += t;
                    if (q >= 0.0) {
                        z = p + std::copysign(z, p);
                        wr[nn - 1] = wr[nn] = x + z;
                        if (z != 0.0) wr[nn] = x - w / z;
                        wi[nn - 1] = wi[nn] = 0.0;
                    } else {
                        wr[nn - 1] = wr[nn] = x + p;
                        wi[nn - 1] = -(wi[nn] = z);
                    }
                    nn -= 2;
                } else {                                     // no root yet: a QR step
                    if (its == 60) return false;
                    if (its == 10 || its == 20 || its == 40) {   // exceptional shift
                        t += x;
                        for (int i = 1; i <= nn; ++i) a[i][i] -= x;
                        s = std::fabs(a[nn][nn - 1]) + std::fabs(a[nn - 1][nn - 2]);
                        y = x = 0.75 * s;
                        w = -0.4375 * s * s;
                    }
                    ++its;
                    int m;
                    for (m = nn - 2; m >= l; --m) {
                        z = a[m][m];
                        r = x - z;
                        s = y - z;
                        p = (r * s - w) / a[m + 1][m] + a[m][m + 1];
                        q = a[m + 1][m + 1] - z - r - s;
                        r = a[m + 2][m + 1];
                        s = std::fabs(p) + std::fabs(q) + std::fabs(r);
                        p /= s;
                        q /= s;
                        r /= s;
                        if (m == l) break;
                        u = std::fabs(a[m][m - 1]) * (std::fabs(q) + std::fabs(r));
                        v = std::fabs(p) * (std::fabs(a[m - 1][m - 1]) + std::fabs(z) +
                                            std::fabs(a[m + 1][m + 1]));
                        if (u + v == v) break;
                    }
                    for (int i = m + 2; i <= nn; ++i) {
                        a[i][i - 2] = 0.0;
                        if (i != m + 2) a[i][i - 3] = 0.0;
                    }
                    for (int k = m; k <= nn - 1; ++k) {
                        if (k != m) {
                            p = a[k][k - 1];
                            q = a[k + 1][k - 1];
                            r = 0.0;
                            if (k != nn - 1) r = a[k + 2][k - 1];
                            if ((x = std::fabs(p) + std::fabs(q) + std::fabs(r)) != 0.0) {
                                p /= x;
                                q /= x;
                                r /= x;
                            }
                        }
                        if ((s = std::copysign(std::sqrt(p * p + q * q + r * r), p)) != 0.0) {
                            if (k == m) {
                                if (l != m) a[k][k - 1] = -a[k][k - 1];
                            } else {
                                a[k][k - 1] = -s * x;
                            }
                            p += s;
                            x = p / s;
                            y = q / s;
                            z = r / s;
                            q /= p;
                            r /= p;
                            for (int j = k; j <= nn; ++j) {
                                p = a[k][j] + q * a[k + 1][j];
                                if (k != nn - 1) {
                                    p += r * a[k + 2][j];
                                    a[k + 2][j] -= p * z;
                                }
                                a[k + 1][j] -= p * y;
                                a[k][j] -= p * x;
                            }
                            int mmin = nn < k + 3 ? nn : k + 3;
                            for (int i = l; i <= mmin; ++i) {
                                p = x * a[i][k] + y * a[i][k + 1];
                                if (k != nn - 1) {
                                    p += z * a[i][k + 2];
                                    a[i][k + 2] -= p * r;
                                }
                                a[i][k + 1] -= p * q;
                                a[i][k] -= p;
                            }
                        }
                    }
                }
            }
        } while (l < nn - 1);
    }
    return true;
}

inline double polyval(const double* poly, int size, double x) {
    double y = 0.0;
    for (int i = 0; i < size; ++i) y = y * x + poly[i];
    return y;
}

// _polish_real_roots(poly, np.roots(poly)): the (nearly) real roots of poly (highest power
// first, size <= 5 coefficients), each Newton-polished three times on the full polynomial.
inline int real_roots(const double* poly, int size, double out[MAX_DEGREE]) {
    int first = 0, last = size - 1;
    while (first < size && poly[first] == 0.0) ++first;
    if (first == size) return 0;
    while (poly[last] == 0.0) --last;
    double wr[MAX_DEGREE + 1] = {0.0}, wi[MAX_DEGREE + 1] = {0.0};
    int degree = last - first, count = 0;
    if (degree >= 1) {
        double a[MAX_DEGREE + 1][MAX_DEGREE + 1] = {{0.0}};
        for (int j = 1; j <= degree; ++j) a[1][j] = -poly[first + j] / poly[first];
        for (int i = 2; i <= degree; ++i) a[i][i - 1] = 1.0;
        balance(a, degree);
        if (!hessenberg_eigenvalues(a, degree, wr, wi)) return 0;
        count = degree;
    }
    double roots_re[MAX_DEGREE], roots_im[MAX_DEGREE];
    for (int i = 0; i < count; ++i) {
        roots_re[i] = wr[i + 1];
        roots_im[i] = wi[i + 1];
    }
    for (int i = 0; i < size - 1 - last; ++i, ++count) roots_re[count] = roots_im[count] = 0.0;
    double derivative[MAX_DEGREE];
    for (int i = 0; i < size - 1; ++i) derivative[i] = poly[i] * (size - 1 - i);
    int found = 0;
    for (int i = 0; i < count; ++i) {
        if (std::fabs(roots_im[i]) > 1e-5 * (1.0 + std::fabs(roots_re[i]))) continue;
        double x = roots_re[i];
        for (int k = 0; k < 3; ++k) {
            double slope = polyval(derivative, size - 1, x);
            if (slope == 0.0) break;
            x -= polyval(poly, size, x) / slope;
        }
        out[found++] = x;
    }
    return found;
}

// np.polymul of two coefficient arrays (highest power first).
inline void polymul(const double* a, int na, const double* b, int nb, double* out) {
    for (int i = 0; i < na + nb - 1; ++i) out[i] = 0.0;
    for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j) out[i + j] += a[i] * b[j];
}

}  // namespace analytic_ik
