// The Python side of the Chain object (chain.cpp): construction, argument parsing, reading
// configurations and writing numpy arrays. Included by chain.cpp only (after numpy's header).
#pragma once

#include <vector>

#include "chain_math.hpp"

using arm::Frame;
using arm::MAX_JOINTS;
using arm::Transform;

struct Native {
    arm::Chain chain;
    std::vector<Frame> frames;      // the model's frame table, indexed as in frame_index
    std::vector<char> is_base;      // the frame is {B} itself
};

struct ChainObject {
    PyObject_HEAD
    Native* native;
    PyObject* frame_index;          // dict: frame name → index into native->frames
    PyObject* check_configuration;  // RobotModel.check_configuration: converts or raises
    PyObject* check_batch;          // RobotModel.check_batch
    PyObject* frame_link;           // RobotModel.frame_link: raises UnknownFrameError
    int tool, base;
};

namespace {

bool read_transform(PyObject* object, Transform& T) {
    PyArrayObject* a = reinterpret_cast<PyArrayObject*>(
        PyArray_FROMANY(object, NPY_DOUBLE, 2, 2, NPY_ARRAY_CARRAY_RO));
    if (a == nullptr) return false;
    const bool ok = PyArray_DIM(a, 0) == 4 && PyArray_DIM(a, 1) == 4;
    if (ok) {
        const double* m = static_cast<const double*>(PyArray_DATA(a));
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) T.R[3 * r + c] = m[4 * r + c];
            T.p[r] = m[4 * r + 3];
        }
    } else {
        PyErr_SetString(PyExc_ValueError, "Chain: a transform must be 4x4");
    }
    Py_DECREF(a);
    return ok;
}

void write_transform(const Transform& T, double* out) {
    for (int r = 0; r < 3; ++r) {
        out[4 * r] = T.R[3 * r];
        out[4 * r + 1] = T.R[3 * r + 1];
        out[4 * r + 2] = T.R[3 * r + 2];
        out[4 * r + 3] = T.p[r];
    }
    out[12] = out[13] = out[14] = 0.0;
    out[15] = 1.0;
}

PyObject* transform_array(const Transform& T) {
    npy_intp dims[2] = {4, 4};
    PyObject* out = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (out != nullptr) write_transform(T, static_cast<double*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(out))));
    return out;
}

// Chain(pre, post, revolute, frame_index, frames, check_configuration, check_batch, frame_link)
// pre, post: n transforms 4×4; revolute: n bools; frame_index: {name: i}; frames: [(link, offset
// 4×4 or None)] (link −1: fixed in {B}, the offset is its pose); the three model callables.
int chain_init(ChainObject* self, PyObject* args, PyObject* kwds) {
    PyObject *pre, *post, *revolute, *index, *frames, *check_q, *check_Q, *frame_link;
    static const char* keywords[] = {"pre", "post", "revolute", "frame_index", "frames",
                                     "check_configuration", "check_batch", "frame_link", nullptr};
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOOO!OOOO", const_cast<char**>(keywords), &pre, &post, &revolute,
                                     &PyDict_Type, &index, &frames, &check_q, &check_Q, &frame_link))
        return -1;
    auto* native = new Native();
    const Py_ssize_t n = PySequence_Size(pre);
    bool ok = n >= 0 && n <= MAX_JOINTS && PySequence_Size(post) == n && PySequence_Size(revolute) == n;
    if (!ok && !PyErr_Occurred())
        PyErr_Format(PyExc_ValueError, "Chain: pre, post and revolute must have one entry per joint (at most %d)",
                     MAX_JOINTS);
    native->chain.n = static_cast<int>(n);
    for (Py_ssize_t i = 0; ok && i < n; ++i) {
        arm::Joint j;
        PyObject *p = PySequence_GetItem(pre, i), *q = PySequence_GetItem(post, i), *r = PySequence_GetItem(revolute, i);
        ok = p && q && r && read_transform(p, j.pre) && read_transform(q, j.post);
        const int is_revolute = ok ? PyObject_IsTrue(r) : -1;
        ok = ok && is_revolute >= 0;
        j.revolute = is_revolute == 1;
        j.pre_identity = arm::is_identity(j.pre);
        j.post_identity = arm::is_identity(j.post);
        Py_XDECREF(p), Py_XDECREF(q), Py_XDECREF(r);
        native->chain.joints.push_back(j);
    }
    const Py_ssize_t count = ok ? PySequence_Size(frames) : -1;
    ok = ok && count >= 0;
    for (Py_ssize_t k = 0; ok && k < count; ++k) {
        PyObject* entry = PySequence_GetItem(frames, k);
        PyObject *link = nullptr, *offset = nullptr;
        ok = entry && PyArg_ParseTuple(entry, "OO", &link, &offset);
        Frame f;
        f.link = ok ? static_cast<int>(PyLong_AsLong(link)) : 0;
        ok = ok && !PyErr_Occurred() && f.link >= -1 && f.link <= n;
        f.has_offset = ok && offset != Py_None;
        arm::set_identity(f.offset);
        if (ok && f.has_offset) ok = read_transform(offset, f.offset);
        Py_XDECREF(entry);
        native->frames.push_back(f);
        native->is_base.push_back(f.link == 0 && !f.has_offset);
    }
    if (ok && !PyErr_Occurred()) {
        PyObject *tool = PyDict_GetItemString(index, "tool"), *base = PyDict_GetItemString(index, "base");
        ok = tool && base;
        self->tool = ok ? static_cast<int>(PyLong_AsLong(tool)) : 0;
        self->base = ok ? static_cast<int>(PyLong_AsLong(base)) : 0;
        if (!ok) PyErr_SetString(PyExc_ValueError, "Chain: frame_index must name 'tool' and 'base'");
    }
    if (!ok || PyErr_Occurred()) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "Chain: malformed frame table");
        delete native;
        return -1;
    }
    delete self->native;
    self->native = native;
    PyObject* keep[] = {index, check_q, check_Q, frame_link};
    PyObject** slots[] = {&self->frame_index, &self->check_configuration, &self->check_batch, &self->frame_link};
    for (int k = 0; k < 4; ++k) {
        Py_INCREF(keep[k]);
        Py_XSETREF(*slots[k], keep[k]);
    }
    return 0;
}

// The Chain holds the model's bound methods and the model holds the Chain's (model.fk is
// chain.fk): a reference cycle, so the type takes part in garbage collection.
int chain_traverse(ChainObject* self, visitproc visit, void* arg) {
    Py_VISIT(Py_TYPE(self));
    Py_VISIT(self->frame_index);
    Py_VISIT(self->check_configuration);
    Py_VISIT(self->check_batch);
    Py_VISIT(self->frame_link);
    return 0;
}

int chain_clear(ChainObject* self) {
    Py_CLEAR(self->frame_index);
    Py_CLEAR(self->check_configuration);
    Py_CLEAR(self->check_batch);
    Py_CLEAR(self->frame_link);
    return 0;
}

void chain_dealloc(ChainObject* self) {
    PyObject_GC_UnTrack(self);
    chain_clear(self);
    delete self->native;
    PyTypeObject* type = Py_TYPE(self);
    type->tp_free(reinterpret_cast<PyObject*>(self));
    Py_DECREF(type);                // a heap type (PyType_FromSpec): its instances hold a reference
}

// Fast-call arguments by position or keyword into out[0..count); the first `required` must be given.
bool parse_arguments(const char* function, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames,
                     const char* const* names, int count, int required, PyObject** out) {
    if (nargs > count) {
        PyErr_Format(PyExc_TypeError, "%s() takes at most %d arguments (%zd given)", function, count, nargs);
        return false;
    }
    for (int i = 0; i < count; ++i) out[i] = i < nargs ? args[i] : nullptr;
    const Py_ssize_t nkw = kwnames == nullptr ? 0 : PyTuple_GET_SIZE(kwnames);
    for (Py_ssize_t k = 0; k < nkw; ++k) {
        PyObject* key = PyTuple_GET_ITEM(kwnames, k);
        int j = 0;
        while (j < count && PyUnicode_CompareWithASCIIString(key, names[j]) != 0) ++j;
        if (j == count) {
            PyErr_Format(PyExc_TypeError, "%s() got an unexpected keyword argument %R", function, key);
            return false;
        }
        if (out[j] != nullptr) {
            PyErr_Format(PyExc_TypeError, "%s() got multiple values for argument '%s'", function, names[j]);
            return false;
        }
        out[j] = args[nargs + k];
    }
    for (int i = 0; i < required; ++i) {
        if (out[i] == nullptr) {
            PyErr_Format(PyExc_TypeError, "%s() missing required argument '%s'", function, names[i]);
            return false;
        }
    }
    return true;
}

// The index of a named frame (name == nullptr: the default); -1 with the model's error raised.
int frame_index(ChainObject* self, PyObject* name, int fallback) {
    if (name == nullptr) return fallback;
    PyObject* value = PyDict_GetItemWithError(self->frame_index, name);
    if (value != nullptr) return static_cast<int>(PyLong_AsLong(value));
    PyErr_Clear();                                 // an unhashable name is just unknown
    PyObject* answer = PyObject_CallOneArg(self->frame_link, name);   // raises UnknownFrameError
    if (answer != nullptr) {
        Py_DECREF(answer);
        PyErr_Format(PyExc_ValueError, "unknown frame %R", name);
    }
    return -1;
}

// A tip: a frame on a link (the station is not one: frame_link says so).
int tip_index(ChainObject* self, PyObject* name) {
    const int k = frame_index(self, name, self->tool);
    if (k < 0 || self->native->frames[k].link >= 0) return k;
    PyObject* answer = PyObject_CallOneArg(self->frame_link, name);
    if (answer != nullptr) {
        Py_DECREF(answer);
        PyErr_Format(PyExc_ValueError, "frame %R is not attached to a link", name);
    }
    return -1;
}

// A float64 vector of n finite values, read into out (strided); false (no error set) otherwise.
bool read_vector(PyObject* object, int n, double* out, bool finite) {
    if (!PyArray_Check(object)) return false;
    PyArrayObject* a = reinterpret_cast<PyArrayObject*>(object);
    if (PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != n || PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_ISBEHAVED_RO(a))
        return false;
    const char* data = PyArray_BYTES(a);
    const npy_intp stride = PyArray_STRIDE(a, 0);
    bool ok = true;
    for (int i = 0; i < n; ++i) {
        out[i] = *reinterpret_cast<const double*>(data + i * stride);
        ok = ok && (!finite || std::isfinite(out[i]));
    }
    return ok;
}

// q into out: the fast path, else through the model's check_configuration (converts or raises).
bool read_configuration(ChainObject* self, PyObject* q, double* out) {
    const int n = self->native->chain.n;
    if (read_vector(q, n, out, true)) return true;
    PyObject* checked = PyObject_CallOneArg(self->check_configuration, q);
    if (checked == nullptr) return false;
    const bool ok = read_vector(checked, n, out, true);
    Py_DECREF(checked);
    if (!ok) PyErr_Format(PyExc_ValueError, "q must be %d finite joint values", n);
    return ok;
}

// A batch of configurations (N, n): a strided view of a float64 array that it keeps alive.
struct Batch {
    PyObject* owner = nullptr;
    const char* data = nullptr;
    npy_intp rows = 0, row_stride = 0, column_stride = 0;
    ~Batch() { Py_XDECREF(owner); }
    void row(npy_intp k, int n, double* q) const {
        for (int i = 0; i < n; ++i) q[i] = *reinterpret_cast<const double*>(data + k * row_stride + i * column_stride);
    }
};

bool view_batch(PyObject* object, int n, Batch& batch) {
    if (!PyArray_Check(object)) return false;
    PyArrayObject* a = reinterpret_cast<PyArrayObject*>(object);
    if (PyArray_NDIM(a) != 2 || PyArray_DIM(a, 1) != n || PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_ISBEHAVED_RO(a))
        return false;
    batch.data = PyArray_BYTES(a);
    batch.rows = PyArray_DIM(a, 0);
    batch.row_stride = PyArray_STRIDE(a, 0);
    batch.column_stride = PyArray_STRIDE(a, 1);
    double q[MAX_JOINTS];
    for (npy_intp k = 0; k < batch.rows; ++k) {
        batch.row(k, n, q);
        for (int i = 0; i < n; ++i)
            if (!std::isfinite(q[i])) return false;
    }
    Py_INCREF(object);
    batch.owner = object;
    return true;
}

bool read_batch(ChainObject* self, PyObject* Q, Batch& batch) {
    const int n = self->native->chain.n;
    if (view_batch(Q, n, batch)) return true;
    PyObject* checked = PyObject_CallOneArg(self->check_batch, Q);
    if (checked == nullptr) return false;
    const bool ok = view_batch(checked, n, batch);
    Py_DECREF(checked);
    if (!ok) PyErr_Format(PyExc_ValueError, "Q must be (N, %d) finite joint values", n);
    return ok;
}

// F22/F23 into out (6×n, row-major): the tip's Jacobian in {B}, turned into frame f unless f is {B}.
void jacobian_into(const ChainObject* self, const double* q, int f, int t, double* out) {
    const Native& native = *self->native;
    const int n = native.chain.n;
    double J[6 * MAX_JOINTS];
    Transform T;
    native.chain.pose_and_jacobian(q, native.frames[t], T, J);
    if (!native.is_base[f]) {
        if (f == t) {
            arm::express_in(T.R, n, J);
        } else {
            Transform F;
            native.chain.pose(q, native.frames[f], F);
            arm::express_in(F.R, n, J);
        }
    }
    for (int r = 0; r < 6; ++r)
        for (int i = 0; i < n; ++i) out[r * n + i] = J[6 * i + r];
}

}  // namespace
