// The chain's forward kinematics and geometric Jacobian (F12, F13, F22), plain C++17.
//
// A transform is kept as its top 3x4 rows (R row-major, then p); the bottom row [0 0 0 1] is
// never stored. Every joint is pre_i * motion(q_i) * post_i (arm_kinematics/model.py): the
// motion is Rz(q) (revolute) or Tz(q) (prismatic), so right-multiplying by it touches only
// columns 0-1 (Rz) or the origin (Tz). Identity factors (post_i of a modified-DH model) are
// skipped. Nothing here allocates or touches Python: the binding (chain.cpp) and the numeric IK
// (chain_ik.hpp) call it with stack buffers.
#pragma once

#include <cmath>
#include <vector>

namespace arm {

constexpr int MAX_JOINTS = 32;   // a chain longer than this is refused at construction

struct Transform {
    double R[9];   // row-major rotation
    double p[3];   // origin
};

inline void set_identity(Transform& T) {
    for (int k = 0; k < 9; ++k) T.R[k] = (k % 4 == 0) ? 1.0 : 0.0;
    T.p[0] = T.p[1] = T.p[2] = 0.0;
}

// C = A B (C must not alias A or B).
inline void multiply(const Transform& A, const Transform& B, Transform& C) {
    for (int r = 0; r < 3; ++r) {
        const double a0 = A.R[3 * r], a1 = A.R[3 * r + 1], a2 = A.R[3 * r + 2];
        for (int c = 0; c < 3; ++c) C.R[3 * r + c] = a0 * B.R[c] + a1 * B.R[3 + c] + a2 * B.R[6 + c];
        C.p[r] = a0 * B.p[0] + a1 * B.p[1] + a2 * B.p[2] + A.p[r];
    }
}

// T = T Rz(angle), given c = cos(angle), s = sin(angle): mixes columns 0 and 1.
inline void turn_z(Transform& T, double c, double s) {
    for (int r = 0; r < 3; ++r) {
        const double x = T.R[3 * r], y = T.R[3 * r + 1];
        T.R[3 * r] = c * x + s * y;
        T.R[3 * r + 1] = c * y - s * x;
    }
}

// T = T Tz(d): moves the origin along column 2.
inline void slide_z(Transform& T, double d) {
    for (int r = 0; r < 3; ++r) T.p[r] += d * T.R[3 * r + 2];
}

// C = A⁻¹ B = [Aᵀ_R B_R, Aᵀ_R (p_B − p_A)] (C must not alias A or B).
inline void inverse_times(const Transform& A, const Transform& B, Transform& C) {
    const double d[3] = {B.p[0] - A.p[0], B.p[1] - A.p[1], B.p[2] - A.p[2]};
    for (int r = 0; r < 3; ++r) {
        const double a0 = A.R[r], a1 = A.R[3 + r], a2 = A.R[6 + r];   // column r of A_R
        for (int c = 0; c < 3; ++c) C.R[3 * r + c] = a0 * B.R[c] + a1 * B.R[3 + c] + a2 * B.R[6 + c];
        C.p[r] = a0 * d[0] + a1 * d[1] + a2 * d[2];
    }
}

inline bool is_identity(const Transform& T) {
    Transform I;
    set_identity(I);
    for (int k = 0; k < 9; ++k)
        if (T.R[k] != I.R[k]) return false;
    return T.p[0] == 0.0 && T.p[1] == 0.0 && T.p[2] == 0.0;
}

struct Joint {
    Transform pre, post;
    bool pre_identity, post_identity, revolute;
};

// A named frame: rigidly attached to link frame {link} with a constant offset (link < 0: a frame
// fixed in {B}, the station ^B_S T, whose pose is the offset itself).
struct Frame {
    int link;
    bool has_offset;
    Transform offset;
};

struct Chain {
    int n = 0;
    std::vector<Joint> joints;

    // Applies joint i to T (T = T pre_i motion_i(q_i) post_i); when axis is given, stores the
    // joint's motion frame (T pre_i) there: its z column is the axis, its origin a point on it.
    inline void apply_joint(int i, double q_i, Transform& T, Transform* axis = nullptr) const {
        const Joint& j = joints[i];
        if (!j.pre_identity) {
            Transform A;
            multiply(T, j.pre, A);
            T = A;
        }
        if (axis != nullptr) *axis = T;
        if (j.revolute) turn_z(T, std::cos(q_i), std::sin(q_i));
        else slide_z(T, q_i);
        if (!j.post_identity) {
            Transform A;
            multiply(T, j.post, A);
            T = A;
        }
    }

    // ^0_k T(q): the link frame {k} (k = 0 .. n).
    inline void link_frame(const double* q, int k, Transform& T) const {
        set_identity(T);
        for (int i = 0; i < k; ++i) apply_joint(i, q[i], T);
    }

    // Every link frame up to {stop}: frames[0..stop].
    inline void link_frames(const double* q, int stop, Transform* frames) const {
        set_identity(frames[0]);
        for (int i = 0; i < stop; ++i) {
            frames[i + 1] = frames[i];
            apply_joint(i, q[i], frames[i + 1]);
        }
    }

    // The pose of a named frame in {B} from the link frames (frames must reach frame.link).
    static inline void frame_pose(const Transform* frames, const Frame& f, Transform& T) {
        if (f.link < 0) T = f.offset;
        else if (!f.has_offset) T = frames[f.link];
        else multiply(frames[f.link], f.offset, T);
    }

    // The pose of a named frame in {B}, computing only the joints it depends on.
    inline void pose(const double* q, const Frame& f, Transform& T) const {
        if (f.link < 0) {
            T = f.offset;
            return;
        }
        Transform L;
        link_frame(q, f.link, L);
        if (f.has_offset) multiply(L, f.offset, T);
        else T = L;
    }

    // F22. The tip's pose ^B_tip T and its 6×n geometric Jacobian in {B} (rows [v; ω],
    // column-major here: J[6 * i + r] is row r of column i). Joints at or beyond tip.link: 0.
    inline void pose_and_jacobian(const double* q, const Frame& tip, Transform& T, double* J) const {
        const int stop = tip.link < 0 ? 0 : tip.link;
        double z[MAX_JOINTS][3], P[MAX_JOINTS][3];
        Transform L, axis;
        set_identity(L);
        for (int i = 0; i < stop; ++i) {
            apply_joint(i, q[i], L, &axis);
            for (int r = 0; r < 3; ++r) {
                z[i][r] = axis.R[3 * r + 2];
                P[i][r] = axis.p[r];
            }
        }
        if (tip.link < 0) T = tip.offset;
        else if (tip.has_offset) multiply(L, tip.offset, T);
        else T = L;
        for (int i = 0; i < n; ++i) {
            double* c = J + 6 * i;
            if (i >= stop) {
                for (int r = 0; r < 6; ++r) c[r] = 0.0;
            } else if (joints[i].revolute) {
                const double dx = T.p[0] - P[i][0], dy = T.p[1] - P[i][1], dz = T.p[2] - P[i][2];
                c[0] = z[i][1] * dz - z[i][2] * dy;
                c[1] = z[i][2] * dx - z[i][0] * dz;
                c[2] = z[i][0] * dy - z[i][1] * dx;
                c[3] = z[i][0];
                c[4] = z[i][1];
                c[5] = z[i][2];
            } else {
                c[0] = z[i][0];
                c[1] = z[i][1];
                c[2] = z[i][2];
                c[3] = c[4] = c[5] = 0.0;
            }
        }
    }
};

// F23: J ← diag(Rᵀ, Rᵀ) J, the Jacobian's rows expressed in a frame whose rotation in {B} is R.
inline void express_in(const double* R, int n, double* J) {
    for (int i = 0; i < n; ++i) {
        double* c = J + 6 * i;
        for (int half = 0; half < 6; half += 3) {
            const double x = c[half], y = c[half + 1], z = c[half + 2];
            for (int r = 0; r < 3; ++r) c[half + r] = R[r] * x + R[3 + r] * y + R[6 + r] * z;
        }
    }
}

}  // namespace arm
