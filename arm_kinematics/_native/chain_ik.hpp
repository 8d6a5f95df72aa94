// Numeric inverse kinematics on the chain kernel (F14 by iteration): Levenberg–Marquardt with
// error-dependent damping, joint limits and seeded restarts. The algorithm, step for step, is
// the one of arm_kinematics/ik/numeric.py (solve_numeric_reference), which documents it and is
// tested against this code; the constants come from there (IKSettings).
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "chain_math.hpp"

namespace arm {

constexpr double TWO_PI = 6.283185307179586;

struct IKSettings {
    double damping_gain;      // c in λ = c‖e‖² + λ₀
    double damping_floor;     // λ₀
    int max_iterations;       // per descent
    int stall_iterations;     // restart when the score has not halved over this many iterations
    int restart_candidates;   // random configurations drawn per restart
    double restart_weight;    // score of a candidate: ‖e_p‖ + w ‖e_o‖
    bool wrap_full_turns;     // a joint whose limits span ≥ 2π goes round instead of stopping
};

struct IKProblem {
    Frame tip;
    Transform goal;           // ^B_G T
    double seed[MAX_JOINTS], lower[MAX_JOINTS], upper[MAX_JOINTS];
    bool active[MAX_JOINTS];
    double position_tolerance, orientation_tolerance;
    double budget;            // s, steady clock, from the call
    std::uint64_t random_seed;
    bool all_solutions;
    long max_attempts;        // 0: no cap
};

struct IKOutcome {
    std::vector<double> solutions;                 // n values per solution, in the order found
    std::vector<double> errors;                    // (position, orientation) per solution
    double best_q[MAX_JOINTS];
    double best_position_error = INFINITY, best_orientation_error = INFINITY;
    long attempts = 0, iterations = 0;
    bool timed_out = false;
};

// SplitMix64 (Steele, Lea & Flood 2014): tiny, seedable, and written the same way in Python.
struct SplitMix64 {
    std::uint64_t state;
    double uniform() {   // [0, 1) with 53 random bits
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    }
};

// Pose error of T against the goal G, in {B}: e = [p_G − p; rotation vector of R_G Rᵀ];
// returns (‖e_p‖, angle) as arm_kinematics.ik.goals.pose_errors does.
inline void pose_error(const Transform& T, const Transform& G, double* e, double& ep, double& eo) {
    for (int r = 0; r < 3; ++r) e[r] = G.p[r] - T.p[r];
    double M[9];   // R_G Rᵀ
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            M[3 * r + c] = G.R[3 * r] * T.R[3 * c] + G.R[3 * r + 1] * T.R[3 * c + 1] + G.R[3 * r + 2] * T.R[3 * c + 2];
    const double sx = 0.5 * (M[7] - M[5]), sy = 0.5 * (M[2] - M[6]), sz = 0.5 * (M[3] - M[1]);
    const double s = std::sqrt(sx * sx + sy * sy + sz * sz), c = 0.5 * (M[0] + M[4] + M[8] - 1.0);
    const double angle = std::atan2(s, c);
    ep = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    eo = angle;
    if (angle < 3.0) {          // θ / sin θ, as its series where sin θ ≈ θ
        const double k = s > 1e-8 ? angle / s : 1.0 + angle * angle / 6.0;
        e[3] = k * sx, e[4] = k * sy, e[5] = k * sz;
        return;
    }
    // near a half turn the skew part vanishes: the axis from the symmetric part (1 − cos θ) a aᵀ
    int i = (M[0] >= M[4] && M[0] >= M[8]) ? 0 : (M[4] >= M[8] ? 1 : 2);
    double a[3];
    const double d = 1.0 - c;
    for (int r = 0; r < 3; ++r) a[r] = 0.5 * (M[3 * r + i] + M[3 * i + r]) - (r == i ? c : 0.0);
    const double norm = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    const double sign = (a[0] * sx + a[1] * sy + a[2] * sz) < 0.0 ? -1.0 : 1.0;
    for (int r = 0; r < 3; ++r) e[3 + r] = d > 0.0 && norm > 0.0 ? sign * angle * a[r] / norm : 0.0;
}

// Solves A x = b for a symmetric positive definite m×m A (row-major) by Cholesky, in place.
// false when a pivot is not positive (the step is then treated as numerically singular).
inline bool cholesky_solve(double* A, int m, double* b) {
    for (int j = 0; j < m; ++j) {
        double d = A[j * m + j];
        for (int k = 0; k < j; ++k) d -= A[j * m + k] * A[j * m + k];
        if (!(d > 0.0)) return false;
        d = std::sqrt(d);
        A[j * m + j] = d;
        for (int i = j + 1; i < m; ++i) {
            double v = A[i * m + j];
            for (int k = 0; k < j; ++k) v -= A[i * m + k] * A[j * m + k];
            A[i * m + j] = v / d;
        }
    }
    for (int i = 0; i < m; ++i) {          // L y = b
        double v = b[i];
        for (int k = 0; k < i; ++k) v -= A[i * m + k] * b[k];
        b[i] = v / A[i * m + i];
    }
    for (int i = m - 1; i >= 0; --i) {     // Lᵀ x = y
        double v = b[i];
        for (int k = i + 1; k < m; ++k) v -= A[k * m + i] * b[k];
        b[i] = v / A[i * m + i];
    }
    return true;
}

// The damped least-squares step Δq = (JᵀJ + λI)⁻¹ Jᵀ e = Jᵀ (JJᵀ + λI)⁻¹ e: the n×n form for
// n ≤ 6, the 6×6 one for redundant arms. J is column-major (6 per column). false if singular.
inline bool damped_step(const double* J, int n, const double* e, double lambda, double* dq) {
    if (n <= 6) {
        double A[36];
        for (int i = 0; i < n; ++i) {
            dq[i] = 0.0;
            for (int r = 0; r < 6; ++r) dq[i] += J[6 * i + r] * e[r];
            for (int j = 0; j <= i; ++j) {
                double v = 0.0;
                for (int r = 0; r < 6; ++r) v += J[6 * i + r] * J[6 * j + r];
                A[i * n + j] = A[j * n + i] = v;
            }
            A[i * n + i] += lambda;
        }
        return cholesky_solve(A, n, dq);
    }
    double B[36], y[6];
    for (int r = 0; r < 6; ++r) {
        y[r] = e[r];
        for (int s = 0; s <= r; ++s) {
            double v = 0.0;
            for (int i = 0; i < n; ++i) v += J[6 * i + r] * J[6 * i + s];
            B[r * 6 + s] = B[s * 6 + r] = v;
        }
        B[r * 6 + r] += lambda;
    }
    if (!cholesky_solve(B, 6, y)) return false;
    for (int i = 0; i < n; ++i) {
        dq[i] = 0.0;
        for (int r = 0; r < 6; ++r) dq[i] += J[6 * i + r] * y[r];
    }
    return true;
}

// Projects q + Δq onto the limit box; a turnable joint (limits spanning a full turn) goes round
// by the fewest turns instead. Returns whether a non-turnable joint was stopped at a limit.
inline bool project_into_limits(int n, const double* lower, const double* upper, const bool* turnable,
                                double* q) {
    bool clamped = false;
    for (int i = 0; i < n; ++i) {
        const double x = q[i], lo = lower[i], hi = upper[i];
        if (x > hi) {
            if (turnable[i]) q[i] = x - TWO_PI * std::ceil((x - hi) / TWO_PI);
            else q[i] = hi, clamped = true;
        } else if (x < lo) {
            if (turnable[i]) q[i] = x + TWO_PI * std::ceil((lo - x) / TWO_PI);
            else q[i] = lo, clamped = true;
        }
    }
    return clamped;
}

// LM with restarts; see arm_kinematics/ik/numeric.py for the algorithm and its reasons.
inline void solve_numeric(const Chain& chain, const IKProblem& P, const IKSettings& S, IKOutcome& out) {
    using clock = std::chrono::steady_clock;
    const auto deadline = clock::now() + std::chrono::duration_cast<clock::duration>(
        std::chrono::duration<double>(P.budget));
    const int n = chain.n;
    double start[MAX_JOINTS], q[MAX_JOINTS], dq[MAX_JOINTS], J[6 * MAX_JOINTS], e[6];
    double sample_lower[MAX_JOINTS], sample_upper[MAX_JOINTS];
    bool turnable[MAX_JOINTS];
    std::vector<double> history(S.max_iterations);
    for (int i = 0; i < n; ++i) {
        const double lo = P.lower[i], hi = P.upper[i];
        start[i] = q[i] = std::fmin(std::fmax(P.seed[i], lo), hi);
        turnable[i] = S.wrap_full_turns && chain.joints[i].revolute && std::isfinite(lo) && std::isfinite(hi)
                      && hi - lo >= TWO_PI;
        sample_lower[i] = std::isfinite(lo) ? lo : (std::isfinite(hi) ? hi - TWO_PI : -M_PI);
        sample_upper[i] = std::isfinite(hi) ? hi : sample_lower[i] + TWO_PI;
        out.best_q[i] = q[i];
    }
    double best_score = INFINITY;
    SplitMix64 rng{P.random_seed};
    Transform T;
    bool timed_out = false, found = false;
    while (true) {
        ++out.attempts;
        int h = 0;
        bool clamped = false;
        for (int it = 0; it < S.max_iterations; ++it) {
            ++out.iterations;
            double ep, eo;
            chain.pose_and_jacobian(q, P.tip, T, J);
            pose_error(T, P.goal, e, ep, eo);
            const double score = ep + eo;
            if (score < best_score) {
                best_score = score;
                out.best_position_error = ep, out.best_orientation_error = eo;
                for (int i = 0; i < n; ++i) out.best_q[i] = q[i];
            }
            if (ep <= P.position_tolerance && eo <= P.orientation_tolerance) {
                out.solutions.insert(out.solutions.end(), q, q + n);
                out.errors.push_back(ep);
                out.errors.push_back(eo);
                found = true;
                break;
            }
            history[h++] = score;
            if (h > S.stall_iterations && score > 0.5 * history[h - 1 - S.stall_iterations]) break;
            if (clock::now() > deadline) {
                timed_out = true;
                break;
            }
            for (int i = 0; i < n; ++i) {
                double* c = J + 6 * i;
                bool blocked = !P.active[i];
                if (!blocked && clamped && (q[i] <= P.lower[i] || q[i] >= P.upper[i])) {
                    // held at a limit that the gradient Jᵀe pushes further out: no part in the step
                    double g = 0.0;
                    for (int r = 0; r < 6; ++r) g += c[r] * e[r];
                    blocked = (q[i] <= P.lower[i] && g < 0.0) || (q[i] >= P.upper[i] && g > 0.0);
                }
                if (blocked)
                    for (int r = 0; r < 6; ++r) c[r] = 0.0;
            }
            const double lambda = S.damping_gain * (ep * ep + eo * eo) + S.damping_floor;
            if (!damped_step(J, n, e, lambda, dq)) break;          // numerically singular: restart
            double sum = 0.0;
            for (int i = 0; i < n; ++i) sum += dq[i];
            if (!std::isfinite(sum)) break;
            for (int i = 0; i < n; ++i) q[i] += dq[i];
            clamped = project_into_limits(n, P.lower, P.upper, turnable, q);
        }
        if (timed_out || (found && !P.all_solutions)) break;
        if (P.max_attempts > 0 && out.attempts >= P.max_attempts) break;
        if (clock::now() > deadline) {
            timed_out = true;
            break;
        }
        // restart from the candidate whose tip is nearest the goal (FK only)
        double best_candidate = INFINITY, c[MAX_JOINTS];
        for (int k = 0; k < S.restart_candidates; ++k) {
            for (int i = 0; i < n; ++i) {     // one draw per joint, frozen ones too (kept at the seed)
                const double u = rng.uniform();
                c[i] = P.active[i] ? sample_lower[i] + (sample_upper[i] - sample_lower[i]) * u : start[i];
            }
            if (S.restart_candidates == 1) {
                for (int i = 0; i < n; ++i) q[i] = c[i];
                break;
            }
            double ep, eo;
            chain.pose(c, P.tip, T);
            pose_error(T, P.goal, e, ep, eo);
            const double score = ep + S.restart_weight * eo;
            if (score < best_candidate) {
                best_candidate = score;
                for (int i = 0; i < n; ++i) q[i] = c[i];
            }
        }
    }
    out.timed_out = timed_out && !found;
}

}  // namespace arm
