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

#include "analytic_ik_load.hpp"

using namespace analytic_ik;

enum Code { SOLVED = 0, OUT_OF_REACH = 1, NO_CANDIDATE = 2, NONE_FITS = 3, BAD_GOAL = 4, BAD_SEED = 5 };
constexpr double BOUND_SLACK = 1e-9;   // reach.BOUND_SLACK

static PyObject* numpy_empty = nullptr;   // numpy.empty, for the arrays of the answer
static PyObject* code_tuples[6] = {nullptr};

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

// ---- Tip: its solve and rank, in their own file (they use the types and statics above) ---------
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
