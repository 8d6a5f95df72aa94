// arm_kinematics._native.chain: the serial chain's FK, Jacobians and numeric IK, compiled.
//
// One Chain object per RobotModel (built by arm_kinematics/fast_kinematics.py from the model's
// pre_i / post_i factors and its frame table). Its methods are RobotModel's public fk,
// jacobian, link_frames and their batch forms, with the same arguments, and the numeric IK
// loop (chain_ik.hpp). A float64 vector of n finite values takes the fast path; anything else
// (a list, ints, a wrong length, NaN) goes to the model's own check_configuration, which
// converts it or raises the ValueError naming the problem. Frames are looked up by name in
// the model's table; an unknown name is reported by the model's frame_link (UnknownFrameError).
// Nothing is shared between calls, so one Chain serves any number of threads.
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <vector>

#include "chain_ik.hpp"
#include "chain_py.hpp"

using arm::Frame;
using arm::MAX_JOINTS;
using arm::Transform;

namespace {

// fk(q, frame="tool", reference="base"): ^reference_frame T(q), 4×4.
PyObject* chain_fk(ChainObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
    static const char* names[] = {"q", "frame", "reference"};
    PyObject* a[3];
    if (!parse_arguments("fk", args, nargs, kwnames, names, 3, 1, a)) return nullptr;
    double q[MAX_JOINTS];
    const int f = frame_index(self, a[1], self->tool), r = f < 0 ? -1 : frame_index(self, a[2], self->base);
    if (r < 0 || !read_configuration(self, a[0], q)) return nullptr;
    const arm::Chain& chain = self->native->chain;
    const Frame& F = self->native->frames[f];
    const Frame& G = self->native->frames[r];
    Transform T;
    if (self->native->is_base[r]) {
        chain.pose(q, F, T);
    } else {
        Transform frames[MAX_JOINTS + 1], A, B;
        chain.link_frames(q, F.link > G.link ? F.link : G.link, frames);
        arm::Chain::frame_pose(frames, F, A);
        arm::Chain::frame_pose(frames, G, B);
        arm::inverse_times(B, A, T);
    }
    return transform_array(T);
}

// jacobian(q, frame="base", tip="tool"): 6×n [v; ω] of tip's origin, rows expressed in frame.
PyObject* chain_jacobian(ChainObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
    static const char* names[] = {"q", "frame", "tip"};
    PyObject* a[3];
    if (!parse_arguments("jacobian", args, nargs, kwnames, names, 3, 1, a)) return nullptr;
    const int t = tip_index(self, a[2]), f = t < 0 ? -1 : frame_index(self, a[1], self->base);
    double q[MAX_JOINTS];
    if (f < 0 || !read_configuration(self, a[0], q)) return nullptr;
    const int n = self->native->chain.n;
    npy_intp dims[2] = {6, n};
    PyObject* out = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (out == nullptr) return nullptr;
    jacobian_into(self, q, f, t, static_cast<double*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(out))));
    return out;
}

// link_frames(q): (n+1, 4, 4), ^0_i T for i = 0..n.
PyObject* chain_link_frames(ChainObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
    static const char* names[] = {"q"};
    PyObject* a[1];
    double q[MAX_JOINTS];
    if (!parse_arguments("link_frames", args, nargs, kwnames, names, 1, 1, a) || !read_configuration(self, a[0], q))
        return nullptr;
    const int n = self->native->chain.n;
    npy_intp dims[3] = {n + 1, 4, 4};
    PyObject* out = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (out == nullptr) return nullptr;
    Transform frames[MAX_JOINTS + 1];
    self->native->chain.link_frames(q, n, frames);
    double* data = static_cast<double*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(out)));
    for (int k = 0; k <= n; ++k) write_transform(frames[k], data + 16 * k);
    return out;
}

// fk_batch(Q, frame="tool"): (N, 4, 4).
PyObject* chain_fk_batch(ChainObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
    static const char* names[] = {"Q", "frame"};
    PyObject* a[2];
    if (!parse_arguments("fk_batch", args, nargs, kwnames, names, 2, 1, a)) return nullptr;
    const int f = frame_index(self, a[1], self->tool);
    Batch Q;
    if (f < 0 || !read_batch(self, a[0], Q)) return nullptr;
    npy_intp dims[3] = {Q.rows, 4, 4};
    PyObject* out = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (out == nullptr) return nullptr;
    double* data = static_cast<double*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(out)));
    const arm::Chain& chain = self->native->chain;
    const Frame& F = self->native->frames[f];
    Py_BEGIN_ALLOW_THREADS
    double q[MAX_JOINTS];
    Transform T;
    for (npy_intp k = 0; k < Q.rows; ++k) {
        Q.row(k, chain.n, q);
        chain.pose(q, F, T);
        write_transform(T, data + 16 * k);
    }
    Py_END_ALLOW_THREADS
    return out;
}

// link_frames_batch(Q): (N, n+1, 4, 4).
PyObject* chain_link_frames_batch(ChainObject* self, PyObject* const* args, Py_ssize_t nargs,
                                  PyObject* kwnames) {
    static const char* names[] = {"Q"};
    PyObject* a[1];
    Batch Q;
    if (!parse_arguments("link_frames_batch", args, nargs, kwnames, names, 1, 1, a) || !read_batch(self, a[0], Q))
        return nullptr;
    const arm::Chain& chain = self->native->chain;
    const int n = chain.n;
    npy_intp dims[4] = {Q.rows, n + 1, 4, 4};
    PyObject* out = PyArray_SimpleNew(4, dims, NPY_DOUBLE);
    if (out == nullptr) return nullptr;
    double* data = static_cast<double*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(out)));
    Py_BEGIN_ALLOW_THREADS
    double q[MAX_JOINTS];
    Transform frames[MAX_JOINTS + 1];
    for (npy_intp k = 0; k < Q.rows; ++k) {
        Q.row(k, n, q);
        chain.link_frames(q, n, frames);
        for (int i = 0; i <= n; ++i) write_transform(frames[i], data + 16 * ((n + 1) * k + i));
    }
    Py_END_ALLOW_THREADS
    return out;
}

// jacobian_batch(Q, frame="base", tip="tool"): (N, 6, n).
PyObject* chain_jacobian_batch(ChainObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
    static const char* names[] = {"Q", "frame", "tip"};
    PyObject* a[3];
    if (!parse_arguments("jacobian_batch", args, nargs, kwnames, names, 3, 1, a)) return nullptr;
    const int t = tip_index(self, a[2]), f = t < 0 ? -1 : frame_index(self, a[1], self->base);
    Batch Q;
    if (f < 0 || !read_batch(self, a[0], Q)) return nullptr;
    const int n = self->native->chain.n;
    npy_intp dims[3] = {Q.rows, 6, n};
    PyObject* out = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (out == nullptr) return nullptr;
    double* data = static_cast<double*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(out)));
    Py_BEGIN_ALLOW_THREADS
    double q[MAX_JOINTS];
    for (npy_intp k = 0; k < Q.rows; ++k) {
        Q.row(k, n, q);
        jacobian_into(self, q, f, t, data + 6 * n * k);
    }
    Py_END_ALLOW_THREADS
    return out;
}

// index(name): the index of a named frame, as solve() takes its tip (UnknownFrameError if unknown).
PyObject* chain_index(ChainObject* self, PyObject* name) {
    const int k = frame_index(self, name, self->tool);
    return k < 0 ? nullptr : PyLong_FromLong(k);
}

// n values of a vector (any float-convertible sequence), infinities allowed.
bool read_values(PyObject* object, int n, double* out, const char* name) {
    if (read_vector(object, n, out, false)) return true;
    PyArrayObject* a = reinterpret_cast<PyArrayObject*>(PyArray_FROMANY(object, NPY_DOUBLE, 1, 1, NPY_ARRAY_CARRAY_RO));
    const bool ok = a != nullptr && read_vector(reinterpret_cast<PyObject*>(a), n, out, false);
    Py_XDECREF(a);
    if (!ok) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "solve: %s must be %d values", name, n);
    }
    return ok;
}

PyObject* vector_array(const double* values, int n) {
    npy_intp dims[1] = {n};
    PyObject* out = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
    if (out != nullptr) {
        double* data = static_cast<double*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(out)));
        for (int i = 0; i < n; ++i) data[i] = values[i];
    }
    return out;
}

// solve(...) → dict as arm_kinematics.ik.numeric.solve_numeric_reference returns (see there).
PyObject* chain_solve(ChainObject* self, PyObject* const* args, Py_ssize_t nargs) {
    if (nargs != 13) {
        PyErr_Format(PyExc_TypeError, "solve() takes 13 arguments (%zd given)", nargs);
        return nullptr;
    }
    const Native& native = *self->native;
    const int n = native.chain.n;
    arm::IKProblem P;
    arm::IKSettings S;
    const long tip = PyLong_AsLong(args[0]);
    if (PyErr_Occurred()) return nullptr;
    if (tip < 0 || tip >= static_cast<long>(native.frames.size()) || native.frames[tip].link < 1) {
        PyErr_SetString(PyExc_ValueError, "solve: tip must be the index of a frame on a moving link");
        return nullptr;
    }
    P.tip = native.frames[tip];
    if (!read_transform(args[1], P.goal) || !read_values(args[2], n, P.seed, "seed") ||
        !read_values(args[3], n, P.lower, "lower") || !read_values(args[4], n, P.upper, "upper"))
        return nullptr;
    for (int i = 0; i < n; ++i) P.active[i] = true;
    if (args[5] != Py_None) {
        double active[MAX_JOINTS];
        if (!read_values(args[5], n, active, "active")) return nullptr;
        for (int i = 0; i < n; ++i) P.active[i] = active[i] != 0.0;
    }
    P.position_tolerance = PyFloat_AsDouble(args[6]);
    P.orientation_tolerance = PyFloat_AsDouble(args[7]);
    P.budget = PyFloat_AsDouble(args[8]);
    P.random_seed = PyLong_AsUnsignedLongLongMask(args[9]);
    const int all = PyObject_IsTrue(args[10]);
    P.all_solutions = all == 1;
    P.max_attempts = args[11] == Py_None ? 0 : PyLong_AsLong(args[11]);
    if (!PyArg_ParseTuple(args[12], "ddiiidp;solve: settings must be (damping_gain, damping_floor, "
                          "max_iterations, stall_iterations, restart_candidates, restart_weight, wrap_full_turns)",
                          &S.damping_gain, &S.damping_floor, &S.max_iterations, &S.stall_iterations,
                          &S.restart_candidates, &S.restart_weight, &S.wrap_full_turns))
        return nullptr;
    if (all < 0 || PyErr_Occurred()) return nullptr;
    if (S.max_iterations < 1 || S.stall_iterations < 1 || S.restart_candidates < 1) {
        PyErr_SetString(PyExc_ValueError, "solve: iteration and candidate counts must be positive");
        return nullptr;
    }
    arm::IKOutcome out;
    Py_BEGIN_ALLOW_THREADS
    arm::solve_numeric(native.chain, P, S, out);
    Py_END_ALLOW_THREADS
    const Py_ssize_t found = static_cast<Py_ssize_t>(out.errors.size() / 2);
    PyObject *solutions = PyList_New(found), *errors = PyList_New(found);
    for (Py_ssize_t k = 0; solutions && errors && k < found; ++k) {
        PyList_SET_ITEM(solutions, k, vector_array(out.solutions.data() + n * k, n));
        PyList_SET_ITEM(errors, k, Py_BuildValue("(dd)", out.errors[2 * k], out.errors[2 * k + 1]));
    }
    PyObject* best = vector_array(out.best_q, n);
    PyObject* result = nullptr;
    if (solutions && errors && best && !PyErr_Occurred())
        result = Py_BuildValue("{sOsOsOsdsdslslsO}", "solutions", solutions, "errors", errors, "best_q", best,
                               "best_position_error", out.best_position_error, "best_orientation_error",
                               out.best_orientation_error, "attempts", out.attempts, "iterations", out.iterations,
                               "timed_out", out.timed_out ? Py_True : Py_False);
    Py_XDECREF(solutions), Py_XDECREF(errors), Py_XDECREF(best);
    return result;
}

PyMethodDef chain_methods[] = {
    {"fk", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(chain_fk)), METH_FASTCALL | METH_KEYWORDS,
     "fk(q, frame='tool', reference='base'): 4x4 pose of frame in reference (F12, F59)."},
    {"jacobian", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(chain_jacobian)),
     METH_FASTCALL | METH_KEYWORDS, "jacobian(q, frame='base', tip='tool'): 6xn [v; w] of tip, in frame (F22, F23)."},
    {"link_frames", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(chain_link_frames)),
     METH_FASTCALL | METH_KEYWORDS, "link_frames(q): (n+1, 4, 4) link frames in {B} (F13)."},
    {"fk_batch", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(chain_fk_batch)),
     METH_FASTCALL | METH_KEYWORDS, "fk_batch(Q, frame='tool'): (N, 4, 4) poses in {B}."},
    {"link_frames_batch", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(chain_link_frames_batch)),
     METH_FASTCALL | METH_KEYWORDS, "link_frames_batch(Q): (N, n+1, 4, 4)."},
    {"jacobian_batch", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(chain_jacobian_batch)),
     METH_FASTCALL | METH_KEYWORDS, "jacobian_batch(Q, frame='base', tip='tool'): (N, 6, n)."},
    {"index", reinterpret_cast<PyCFunction>(chain_index), METH_O, "index(name): the index of a named frame."},
    {"solve", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(chain_solve)), METH_FASTCALL,
     "solve(tip, goal, seed, lower, upper, active, position_tolerance, orientation_tolerance, budget_s, "
     "random_seed, all_solutions, max_attempts, settings): numeric IK (see arm_kinematics/ik/numeric.py)."},
    {nullptr, nullptr, 0, nullptr},
};

PyType_Slot chain_slots[] = {
    {Py_tp_doc, const_cast<char*>("Chain(pre, post, revolute, frame_index, frames, check_configuration, "
                                  "check_batch, frame_link): see arm_kinematics/fast_kinematics.py")},
    {Py_tp_new, reinterpret_cast<void*>(PyType_GenericNew)},
    {Py_tp_init, reinterpret_cast<void*>(chain_init)},
    {Py_tp_dealloc, reinterpret_cast<void*>(chain_dealloc)},
    {Py_tp_traverse, reinterpret_cast<void*>(chain_traverse)},
    {Py_tp_clear, reinterpret_cast<void*>(chain_clear)},
    {Py_tp_methods, chain_methods},
    {0, nullptr},
};

PyType_Spec chain_spec = {"arm_kinematics._native.chain.Chain", sizeof(ChainObject), 0, Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
                          chain_slots};

PyModuleDef chain_module = {PyModuleDef_HEAD_INIT, "chain",
                            "Compiled FK, Jacobians and numeric IK of a serial chain (see chain.cpp).",
                            -1, nullptr, nullptr, nullptr, nullptr, nullptr};

}  // namespace

PyMODINIT_FUNC PyInit_chain(void) {
    import_array();
    PyObject* module = PyModule_Create(&chain_module);
    if (module == nullptr) return nullptr;
    PyObject* type = PyType_FromSpec(&chain_spec);
    if (type == nullptr || PyModule_AddObject(module, "Chain", type) < 0 ||
        PyModule_AddIntConstant(module, "MAX_JOINTS", MAX_JOINTS) < 0) {
        Py_XDECREF(type);
        Py_DECREF(module);
        return nullptr;
    }
    return module;
}
