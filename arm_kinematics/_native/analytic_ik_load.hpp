// Reading Python values for analytic_ik.cpp (included there only, after Python.h): goals and
// seeds (float64 buffers of any strides, or lists/tuples of floats) and the per-model
// constants that arm_kinematics/ik/native.py passes as dicts of float lists.
#pragma once
#include <cstring>

#include "analytic_ik_chain.hpp"
#include "analytic_ik_parallel.hpp"
#include "analytic_ik_pieper.hpp"

namespace analytic_ik {

struct Kernel {
    bool is_pieper = true;
    Pieper pieper;
    ParallelAxes parallel;
    Chain chain;
    double mid[6], duplicate = 1e-7;

    int candidates(const double B_N_T[16], const double seed[6], double out[][6]) const {
        return is_pieper ? pieper.solve(B_N_T, seed, out) : parallel.solve(B_N_T, seed, out);
    }
};

// ---- reading Python values ----------------------------------------------------------------------
// `count` doubles from a float64 buffer of `ndim` dims (any strides) or a list/tuple of floats.
inline bool read_doubles(PyObject* obj, int ndim, Py_ssize_t rows, Py_ssize_t cols, double* out) {
    if (PyList_CheckExact(obj) || PyTuple_CheckExact(obj)) {
        if (ndim != 1) return false;
        PyObject** items = PySequence_Fast_ITEMS(obj);
        if (PySequence_Fast_GET_SIZE(obj) != rows) return false;
        for (Py_ssize_t i = 0; i < rows; ++i) {
            if (!PyFloat_CheckExact(items[i])) return false;
            out[i] = PyFloat_AS_DOUBLE(items[i]);
        }
        return true;
    }
    Py_buffer view;
    if (PyObject_GetBuffer(obj, &view, PyBUF_RECORDS_RO) != 0) {
        PyErr_Clear();
        return false;
    }
    bool ok = view.itemsize == 8 && view.format && (std::strcmp(view.format, "d") == 0 ||
                                                    std::strcmp(view.format, "<d") == 0 ||
                                                    std::strcmp(view.format, "=d") == 0) &&
              view.ndim == ndim && view.shape[0] == rows && (ndim == 1 || view.shape[1] == cols);
    if (ok) {
        const char* base = static_cast<const char*>(view.buf);
        // an exporter may leave strides NULL (ctypes does): the buffer is then C-contiguous
        const Py_ssize_t row_stride = view.strides ? view.strides[0] : (ndim == 1 ? 8 : cols * 8);
        const Py_ssize_t col_stride = view.strides && ndim == 2 ? view.strides[1] : 8;
        for (Py_ssize_t i = 0; i < rows; ++i)
            for (Py_ssize_t j = 0; j < (ndim == 1 ? 1 : cols); ++j) {
                double v;
                std::memcpy(&v, base + i * row_stride + (ndim == 1 ? 0 : j * col_stride), 8);
                out[i * (ndim == 1 ? 1 : cols) + j] = v;
            }
    }
    PyBuffer_Release(&view);
    return ok;
}

// constants[key] as exactly `count` floats (a ValueError naming the key otherwise).
inline bool get_constants(PyObject* dict, const char* key, double* out, Py_ssize_t count) {
    PyObject* item = PyDict_GetItemString(dict, key);
    if (!item) {
        PyErr_Format(PyExc_ValueError, "analytic_ik: constant %s is missing", key);
        return false;
    }
    PyObject* seq = PySequence_Fast(item, "analytic_ik: constants must be sequences of floats");
    if (!seq) return false;
    bool ok = PySequence_Fast_GET_SIZE(seq) == count;
    for (Py_ssize_t i = 0; ok && i < count; ++i) {
        out[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
        ok = !(out[i] == -1.0 && PyErr_Occurred());
    }
    Py_DECREF(seq);
    if (!ok && !PyErr_Occurred())
        PyErr_Format(PyExc_ValueError, "analytic_ik: constant %s must have %zd values", key, count);
    return ok;
}

inline bool get_vectors(PyObject* dict, const char* key, Vec3* out, int count) {
    double v[3 * 8];
    if (count > 8 || !get_constants(dict, key, v, 3 * count)) return false;
    for (int i = 0; i < count; ++i) out[i] = Vec3{v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    return true;
}

inline bool get_scalar(PyObject* dict, const char* key, double* out) { return get_constants(dict, key, out, 1); }

inline bool load_pieper(PyObject* c, Pieper& P) {
    double v[3];
    if (!get_constants(c, "case_prismatic3_plain", v, 3) || !get_constants(c, "prefix_inv", P.prefix_inv, 16) ||
        !get_constants(c, "suffix_inv", P.suffix_inv, 16) || !get_constants(c, "offsets", P.off, 6))
        return false;
    P.pieper_case = static_cast<int>(v[0]);
    P.prismatic3 = v[1] != 0.0;
    P.plain = v[2] != 0.0;
    const char* names[] = {"ca1", "sa1", "ca2", "sa2", "ca3", "sa3", "ca4", "sa4", "ca5", "sa5", "a1", "a2",
                           "a3", "d2", "d4", "d6", "theta3", "d3", "kA", "kB", "k_const", "d4sa3",
                           "ca4ca5", "sa4sa5", "ca4sa5", "sa4ca5"};
    double* fields[] = {&P.ca1, &P.sa1, &P.ca2, &P.sa2, &P.ca3, &P.sa3, &P.ca4, &P.sa4, &P.ca5,
                        &P.sa5, &P.a1, &P.a2, &P.a3, &P.d2, &P.d4, &P.d6, &P.theta3, &P.d3,
                        &P.kA, &P.kB, &P.k_const, &P.d4sa3, &P.ca4ca5, &P.sa4sa5, &P.ca4sa5, &P.sa4ca5};
    for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); ++i)
        if (!get_scalar(c, names[i], fields[i])) return false;
    return true;
}

inline bool load_parallel(PyObject* c, ParallelAxes& S) {
    double flags[2], c5[2], e1[9];
    Vec3 points[7];
    if (!get_constants(c, "reversed_rank", flags, 2) || !get_constants(c, "C", S.C, 9) ||
        !get_constants(c, "RM_C", S.RM_C, 9) || !get_constants(c, "B_inverse", S.B_inverse, 4) ||
        !get_vectors(c, "h", S.h, 6) || !get_vectors(c, "p1_p12_p23_p34_p45_p56_p6N", points, 7) ||
        !get_constants(c, "e1", e1, 9) || !get_constants(c, "c5", c5, 2) ||
        !get_scalar(c, "sigma3", &S.sigma3) || !get_scalar(c, "sigma4", &S.sigma4) ||
        !get_scalar(c, "d_position", &S.d_position) || !get_constants(c, "u_null", S.u_null, 2) ||
        !get_constants(c, "u_other", S.u_other, 2) || !get_constants(c, "B_other", S.B_other, 2) ||
        !get_constants(c, "sp3", S.sp3, 3))
        return false;
    S.reversed = flags[0] != 0.0;
    S.rank = static_cast<int>(flags[1]);
    S.p1 = points[0]; S.p12 = points[1]; S.p23 = points[2]; S.p34 = points[3];
    S.p45 = points[4]; S.p56 = points[5]; S.p6N = points[6];
    S.ea = Vec3{e1[0], e1[1], e1[2]}; S.eb = Vec3{e1[3], e1[4], e1[5]}; S.ec = Vec3{e1[6], e1[7], e1[8]};
    S.c5_position = c5[0];
    S.c5_rotation = c5[1];
    return true;
}

inline bool load_chain(PyObject* c, Kernel& K) {
    double revolute[6], kinds[6], tolerances[3];
    if (!get_constants(c, "revolute", revolute, 6) || !get_constants(c, "kind", kinds, 6) ||
        !get_constants(c, "lower", K.chain.lower, 6) || !get_constants(c, "upper", K.chain.upper, 6) ||
        !get_vectors(c, "h", K.chain.h, 6) || !get_vectors(c, "p", K.chain.p, 6) ||
        !get_constants(c, "M", K.chain.M, 16) || !get_constants(c, "mid", K.mid, 6) ||
        !get_constants(c, "slack_atol_duplicate", tolerances, 3))
        return false;
    for (int i = 0; i < 6; ++i) {
        K.chain.revolute[i] = revolute[i] != 0.0;
        K.chain.kind[i] = static_cast<int>(kinds[i]);
    }
    K.chain.slack = tolerances[0];
    K.chain.rotation_atol = tolerances[1];
    K.duplicate = tolerances[2];
    return true;
}

}  // namespace analytic_ik
