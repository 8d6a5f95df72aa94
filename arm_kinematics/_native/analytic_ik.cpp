// arm_kinematics._native.analytic_ik: closed-form IK, every solution, in one call from Python.
//
// ClosedForm(kind, chain, constants) holds what does not depend on the goal (built once per
// model by arm_kinematics/ik/native.py from the Python solver's own constants); its .tip(...)
// gives a Tip whose .solve(T_goal, seed, all_solutions, position_tolerance,
// orientation_tolerance) does what solve_ik's closed-form path does: check the goal and the
// seed, the reach ball, the closed form (Pieper or the parallel-axes subproblems), moving the
// candidates into the joint limits, the FK check against both tolerances (the product of
// exponentials: a second formulation of the FK, not the DH product), dropping duplicates and
// ranking by seed distance. It returns a tuple whose first entry is one of the codes below; the
// Python side (arm_kinematics/ik/solve.py) turns it into an IKResult, and for BAD_GOAL /
// BAD_SEED runs the Python checks, which raise the ValueError naming the argument.
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <cmath>
#include <cstring>
#include <new>

#include "analytic_ik_chain.hpp"
#include "analytic_ik_parallel.hpp"
#include "analytic_ik_pieper.hpp"

using namespace analytic_ik;

enum Code { SOLVED = 0, OUT_OF_REACH = 1, NO_CANDIDATE = 2, NONE_FITS = 3, BAD_GOAL = 4, BAD_SEED = 5 };
constexpr double BOUND_SLACK = 1e-9;   // reach.BOUND_SLACK

static PyObject* numpy_empty = nullptr;   // numpy.empty, for the arrays of the answer
static PyObject* code_tuples[6] = {nullptr};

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

typedef struct {
    PyObject_HEAD
    Kernel* kernel;
} ClosedFormObject;

typedef struct {
    PyObject_HEAD
    ClosedFormObject* owner;
    bool plain;                     // the tip is {N} itself
    double tip[16], tip_inv[16];    // ^N_tip T and its inverse
    double centre[3], radius;       // the reach ball of the tip
} TipObject;

// ---- reading Python values ----------------------------------------------------------------------
// `count` doubles from a float64 buffer of `ndim` dims (any strides) or a list/tuple of floats.
static bool read_doubles(PyObject* obj, int ndim, Py_ssize_t rows, Py_ssize_t cols, double* out) {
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
        for (Py_ssize_t i = 0; i < rows; ++i)
            for (Py_ssize_t j = 0; j < (ndim == 1 ? 1 : cols); ++j) {
                double v;
                std::memcpy(&v, base + i * view.strides[0] + (ndim == 1 ? 0 : j * view.strides[1]), 8);
                out[i * (ndim == 1 ? 1 : cols) + j] = v;
            }
    }
    PyBuffer_Release(&view);
    return ok;
}

// constants[key] as exactly `count` floats (a ValueError naming the key otherwise).
static bool get_constants(PyObject* dict, const char* key, double* out, Py_ssize_t count) {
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

static bool get_vectors(PyObject* dict, const char* key, Vec3* out, int count) {
    double v[3 * 8];
    if (count > 8 || !get_constants(dict, key, v, 3 * count)) return false;
    for (int i = 0; i < count; ++i) out[i] = Vec3{v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    return true;
}

static bool get_scalar(PyObject* dict, const char* key, double* out) { return get_constants(dict, key, out, 1); }

static bool load_pieper(PyObject* c, Pieper& P) {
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

static bool load_parallel(PyObject* c, ParallelAxes& S) {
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

static bool load_chain(PyObject* c, Kernel& K) {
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

// ---- ClosedForm ------------------------------------------------------------------------------------
static PyTypeObject ClosedFormType;
static PyTypeObject TipType;

static int closed_form_init(ClosedFormObject* self, PyObject* args, PyObject*) {
    const char* kind;
    PyObject *chain, *constants;
    if (!PyArg_ParseTuple(args, "sO!O!", &kind, &PyDict_Type, &chain, &PyDict_Type, &constants)) return -1;
    Kernel* K = new (std::nothrow) Kernel();
    if (!K) {
        PyErr_NoMemory();
        return -1;
    }
    bool ok;
    if (std::strcmp(kind, "pieper") == 0) {
        ok = load_pieper(constants, K->pieper);
    } else if (std::strcmp(kind, "parallel_axes") == 0) {
        K->is_pieper = false;
        ok = load_parallel(constants, K->parallel);
    } else {
        PyErr_Format(PyExc_ValueError, "analytic_ik: unknown closed form %s", kind);
        ok = false;
    }
    ok = ok && load_chain(chain, *K);
    if (!ok) {
        delete K;
        return -1;
    }
    delete self->kernel;
    self->kernel = K;
    return 0;
}

static void closed_form_dealloc(ClosedFormObject* self) {
    delete self->kernel;
    Py_TYPE(self)->tp_free(reinterpret_cast<PyObject*>(self));
}

static bool ready(ClosedFormObject* self) {
    if (self->kernel) return true;
    PyErr_SetString(PyExc_RuntimeError, "analytic_ik: ClosedForm was not initialised");
    return false;
}

static PyObject* list_of(const double* values, int count) {
    PyObject* list = PyList_New(count);
    for (int i = 0; list && i < count; ++i) PyList_SET_ITEM(list, i, PyFloat_FromDouble(values[i]));
    return list;
}

// candidates(B_N_T, seed): the closed form's raw solutions (not wrapped, not FK-checked).
static PyObject* closed_form_candidates(ClosedFormObject* self, PyObject* args) {
    PyObject *goal, *seed_obj;
    double T[16], seed[6], out[MAX_CANDIDATES][6];
    if (!ready(self) || !PyArg_ParseTuple(args, "OO", &goal, &seed_obj)) return nullptr;
    if (!read_doubles(goal, 2, 4, 4, T) || !read_doubles(seed_obj, 1, 6, 1, seed)) {
        PyErr_SetString(PyExc_ValueError, "candidates: a float 4x4 goal and 6 float seed values are needed");
        return nullptr;
    }
    int count = self->kernel->candidates(T, seed, out);
    PyObject* result = PyList_New(count);
    for (int i = 0; result && i < count; ++i) PyList_SET_ITEM(result, i, list_of(out[i], 6));
    return result;
}

// fk(q): ^B_N T(q) as 4 lists of 4 floats (the product of exponentials).
static PyObject* closed_form_fk(ClosedFormObject* self, PyObject* q_obj) {
    double q[6], T[16];
    if (!ready(self)) return nullptr;
    if (!read_doubles(q_obj, 1, 6, 1, q)) {
        PyErr_SetString(PyExc_ValueError, "fk: 6 float joint values are needed");
        return nullptr;
    }
    self->kernel->chain.fk(q, T);
    PyObject* rows = PyList_New(4);
    for (int i = 0; rows && i < 4; ++i) PyList_SET_ITEM(rows, i, list_of(T + 4 * i, 4));
    return rows;
}

// tip(N_tip_T or None, centre, radius): the Tip that places this frame.
static PyObject* closed_form_tip(ClosedFormObject* self, PyObject* args) {
    PyObject *tip_obj, *centre_obj;
    double radius;
    if (!ready(self) || !PyArg_ParseTuple(args, "OOd", &tip_obj, &centre_obj, &radius)) return nullptr;
    TipObject* tip = PyObject_New(TipObject, &TipType);
    if (!tip) return nullptr;
    Py_INCREF(self);
    tip->owner = self;
    tip->plain = tip_obj == Py_None;
    tip->radius = radius;
    bool ok = read_doubles(centre_obj, 1, 3, 1, tip->centre);
    if (!tip->plain && ok) {
        ok = read_doubles(tip_obj, 2, 4, 4, tip->tip);
        const double* A = tip->tip;                     // the inverse of a rigid transform
        for (int i = 0; ok && i < 3; ++i) {
            for (int j = 0; j < 3; ++j) tip->tip_inv[4 * i + j] = A[4 * j + i];
            tip->tip_inv[4 * i + 3] = -(A[i] * A[3] + A[4 + i] * A[7] + A[8 + i] * A[11]);
        }
        tip->tip_inv[12] = tip->tip_inv[13] = tip->tip_inv[14] = 0.0;
        tip->tip_inv[15] = 1.0;
    }
    if (!ok) {
        Py_DECREF(tip);
        PyErr_SetString(PyExc_ValueError, "tip: a float 4x4 transform (or None) and a float 3-vector centre are needed");
        return nullptr;
    }
    return reinterpret_cast<PyObject*>(tip);
}

static PyMethodDef closed_form_methods[] = {
    {"candidates", reinterpret_cast<PyCFunction>(closed_form_candidates), METH_VARARGS,
     "candidates(B_N_T, seed): every closed-form solution, not wrapped nor FK-checked (lists)."},
    {"fk", reinterpret_cast<PyCFunction>(closed_form_fk), METH_O,
     "fk(q): ^B_N T(q) by the product of exponentials, as 4 lists of 4 floats."},
    {"tip", reinterpret_cast<PyCFunction>(closed_form_tip), METH_VARARGS,
     "tip(N_tip_T or None, centre, radius): a Tip solving for that frame."},
    {nullptr, nullptr, 0, nullptr}};

#include "analytic_ik_solve.hpp"

// ---- the module ----------------------------------------------------------------------------------
static struct PyModuleDef module_def = {PyModuleDef_HEAD_INIT, "analytic_ik",
                                        "Closed-form IK kernels (Pieper, parallel axes): see analytic_ik.cpp.",
                                        -1, nullptr, nullptr, nullptr, nullptr, nullptr};

PyMODINIT_FUNC PyInit_analytic_ik(void) {
    ClosedFormType.tp_name = "arm_kinematics._native.analytic_ik.ClosedForm";
    ClosedFormType.tp_basicsize = sizeof(ClosedFormObject);
    ClosedFormType.tp_flags = Py_TPFLAGS_DEFAULT;
    ClosedFormType.tp_doc = "ClosedForm(kind, chain, constants): a model's closed form, compiled.";
    ClosedFormType.tp_new = PyType_GenericNew;
    ClosedFormType.tp_init = reinterpret_cast<initproc>(closed_form_init);
    ClosedFormType.tp_dealloc = reinterpret_cast<destructor>(closed_form_dealloc);
    ClosedFormType.tp_methods = closed_form_methods;
    TipType.tp_name = "arm_kinematics._native.analytic_ik.Tip";
    TipType.tp_basicsize = sizeof(TipObject);
    TipType.tp_flags = Py_TPFLAGS_DEFAULT;
    TipType.tp_doc = "A frame on the last link that a ClosedForm places (from ClosedForm.tip).";
    TipType.tp_dealloc = reinterpret_cast<destructor>(tip_dealloc);
    TipType.tp_methods = tip_methods;
    if (PyType_Ready(&ClosedFormType) < 0 || PyType_Ready(&TipType) < 0) return nullptr;
    PyObject* numpy = PyImport_ImportModule("numpy");
    if (!numpy) return nullptr;
    numpy_empty = PyObject_GetAttrString(numpy, "empty");
    Py_DECREF(numpy);
    if (!numpy_empty) return nullptr;
    for (int code = 0; code < 6; ++code)
        if (!(code_tuples[code] = Py_BuildValue("(i)", code))) return nullptr;
    PyObject* m = PyModule_Create(&module_def);
    if (!m) return nullptr;
    Py_INCREF(&ClosedFormType);
    Py_INCREF(&TipType);
    if (PyModule_AddObject(m, "ClosedForm", reinterpret_cast<PyObject*>(&ClosedFormType)) < 0 ||
        PyModule_AddObject(m, "Tip", reinterpret_cast<PyObject*>(&TipType)) < 0 ||
        PyModule_AddIntConstant(m, "SOLVED", SOLVED) < 0 || PyModule_AddIntConstant(m, "OUT_OF_REACH", OUT_OF_REACH) < 0 ||
        PyModule_AddIntConstant(m, "NO_CANDIDATE", NO_CANDIDATE) < 0 ||
        PyModule_AddIntConstant(m, "NONE_FITS", NONE_FITS) < 0 || PyModule_AddIntConstant(m, "BAD_GOAL", BAD_GOAL) < 0 ||
        PyModule_AddIntConstant(m, "BAD_SEED", BAD_SEED) < 0) {
        Py_DECREF(m);
        return nullptr;
    }
    return m;
}
