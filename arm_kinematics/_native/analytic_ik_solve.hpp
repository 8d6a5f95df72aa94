// Tip.solve: solve_ik's closed-form path in one call (included by analytic_ik.cpp only).
// Tip.rank: the same for candidates from another solver.
//
// solve(T_goal, seed, all_solutions, position_tolerance, orientation_tolerance) returns
//   (SOLVED, q, solutions, position_error, orientation_error, candidates, outside_limits)
//   (OUT_OF_REACH, distance, radius)      the goal is outside the tip's reach ball
//   (NO_CANDIDATE,)                       the closed form has no solution
//   (NONE_FITS, reaching, candidates, outside_limits)   none within the limits and tolerances
//   (BAD_GOAL,) / (BAD_SEED,)             not a valid float 4x4 transform / 6 finite floats:
//                                         the caller's Python checks say why
// q is a new (6,) array, solutions a list of rows of one (k, 6) array, nearest the seed first.
#pragma once

static void tip_dealloc(TipObject* self) {
    Py_XDECREF(self->owner);
    PyObject_Free(self);
}

// (SOLVED, q, solutions, ...): q and the solutions are the rows of one new (count + 1, n) float64
// array (numpy.empty, filled through the buffer protocol): q is row 0, the solutions rows 1...
static PyObject* answer(const double (*kept)[6], int count, int n, double ep, double eo, int candidates,
                        int outside) {
    PyObject* shape = Py_BuildValue("(ii)", count + 1, n);
    PyObject* array = shape ? PyObject_CallOneArg(numpy_empty, shape) : nullptr;
    Py_XDECREF(shape);
    if (!array) return nullptr;
    Py_buffer view;
    if (PyObject_GetBuffer(array, &view, PyBUF_CONTIG) != 0) {
        Py_DECREF(array);
        return nullptr;
    }
    double* data = static_cast<double*>(view.buf);
    std::memcpy(data, kept[0], sizeof(double) * n);
    for (int i = 0; i < count; ++i) std::memcpy(data + (i + 1) * n, kept[i], sizeof(double) * n);
    PyBuffer_Release(&view);
    PyObject *result = PyTuple_New(7), *solutions = PyList_New(count);
    bool ok = result && solutions;
    for (int i = 0; ok && i <= count; ++i) {
        PyObject* row = PySequence_GetItem(array, i);     // a view of row i
        ok = row != nullptr;
        if (ok && i == 0)
            PyTuple_SET_ITEM(result, 1, row);
        else if (ok)
            PyList_SET_ITEM(solutions, i - 1, row);
    }
    Py_DECREF(array);
    PyObject* numbers[5] = {PyLong_FromLong(SOLVED), PyFloat_FromDouble(ep), PyFloat_FromDouble(eo),
                            PyLong_FromLong(candidates), PyLong_FromLong(outside)};
    for (PyObject* number : numbers) ok = ok && number;
    if (!ok) {
        Py_XDECREF(result);
        Py_XDECREF(solutions);
        for (PyObject* number : numbers) Py_XDECREF(number);
        return nullptr;
    }
    PyTuple_SET_ITEM(result, 0, numbers[0]);
    PyTuple_SET_ITEM(result, 2, solutions);
    PyTuple_SET_ITEM(result, 3, numbers[1]);
    PyTuple_SET_ITEM(result, 4, numbers[2]);
    PyTuple_SET_ITEM(result, 5, numbers[3]);
    PyTuple_SET_ITEM(result, 6, numbers[4]);
    return result;
}

static PyObject* code_only(Code code) {
    Py_INCREF(code_tuples[code]);
    return code_tuples[code];
}

// The arguments shared by solve and rank, checked: nullptr and a code tuple in *refusal when the
// goal or the seed is not what the kernel reads (the caller's Python checks then say why).
struct Request {
    double G[16], seed[6], position_tolerance, orientation_tolerance;
    int all_solutions;
};

static bool parse_request(TipObject* self, PyObject* const* args, Request& R, PyObject** refusal) {
    const Kernel& K = *self->owner->kernel;
    const int n = K.chain.n;
    *refusal = nullptr;
    if (!read_doubles(args[0], 2, 4, 4, R.G) || !K.chain.valid_transform(R.G)) {
        *refusal = code_only(BAD_GOAL);
        return false;
    }
    if (args[1] == Py_None) {
        std::memcpy(R.seed, K.mid, sizeof(R.seed));
    } else {
        double sum = 0.0;
        bool ok = read_doubles(args[1], 1, n, 1, R.seed);
        for (int i = 0; ok && i < n; ++i) sum += R.seed[i];
        if (!ok || !std::isfinite(sum)) {
            *refusal = code_only(BAD_SEED);
            return false;
        }
    }
    R.all_solutions = PyObject_IsTrue(args[2]);
    R.position_tolerance = PyFloat_AsDouble(args[3]);
    R.orientation_tolerance = PyFloat_AsDouble(args[4]);
    return !(R.all_solutions < 0 || PyErr_Occurred());
}

// goals.pose_errors of the tip at the configuration whose ^B_N T is T_N, against the goal.
static bool reaches(const TipObject* self, const Request& R, const double T_N[16], double* ep, double* eo) {
    double T_tip[16];
    if (!self->plain) compose(T_N, self->tip, T_tip);
    pose_errors(self->plain ? T_N : T_tip, R.G, ep, eo);
    return *ep <= R.position_tolerance && *eo <= R.orientation_tolerance;
}

// Candidates -> the answer: wrap_into_limits, a stable insertion sort by seed distance (ties keep
// their order), then the FK check in that order; with all_solutions, branches meeting at a
// singularity (within the duplicate tolerance in every joint) count once, the nearest kept.
static PyObject* rank_and_check(const TipObject* self, const Request& R, const double (*raw)[6], int count) {
    const Kernel& K = *self->owner->kernel;
    const Chain& chain = K.chain;
    const int n = chain.n;
    if (count == 0) return code_only(NO_CANDIDATE);
    double wrapped[MAX_CANDIDATES][6], distances[MAX_CANDIDATES];
    int order[MAX_CANDIDATES], ranked = 0, outside = 0;
    for (int c = 0; c < count; ++c) {
        double d;
        if (!chain.wrap(raw[c], R.seed, wrapped[c], &d)) {
            ++outside;
            continue;
        }
        distances[c] = d;
        int at = ranked++;
        while (at > 0 && distances[order[at - 1]] > d) {
            order[at] = order[at - 1];
            --at;
        }
        order[at] = c;
    }
    double kept[MAX_CANDIDATES][6], ep = INFINITY, eo = INFINITY, T_N[16];
    double partial[MAX_CANDIDATES][7][12];            // the FK's partial products per candidate
    int found = 0, computed[MAX_CANDIDATES], n_computed = 0;
    for (int r = 0; r < ranked; ++r) {
        const double* q = wrapped[order[r]];
        bool duplicate = false;
        for (int k = 0; R.all_solutions && k < found && !duplicate; ++k) {
            bool same = true;
            for (int j = 0; j < n && same; ++j) same = std::fabs(q[j] - kept[k][j]) <= K.duplicate;
            duplicate = same;
        }
        if (duplicate) continue;
        // joints 1..depth equal to those of a candidate checked before: start from its product
        int depth = 0, from = -1;
        for (int k = 0; k < n_computed; ++k) {
            const double* other = wrapped[computed[k]];
            int d = 0;
            while (d < n && other[d] == q[d]) ++d;
            if (d > depth) {
                depth = d;
                from = computed[k];
            }
        }
        double (*P)[12] = partial[order[r]];
        if (from < 0)
            Chain::identity_partial(P[0]);
        else
            std::memcpy(P, partial[from], sizeof(double) * 12 * (depth + 1));
        chain.fk_from(q, depth, P);
        computed[n_computed++] = order[r];
        chain.finish(P[n], T_N);
        double e_position, e_orientation;
        if (reaches(self, R, T_N, &e_position, &e_orientation)) {
            std::memcpy(kept[found], q, sizeof(kept[0]));
            if (found++ == 0) {
                ep = e_position;
                eo = e_orientation;
            }
            if (!R.all_solutions) break;
        }
    }
    if (found == 0) {
        int reaching = 0;                               // candidates that reach, ignoring the limits
        for (int c = 0; c < count; ++c) {
            double e_position, e_orientation;
            chain.fk(raw[c], T_N);
            reaching += reaches(self, R, T_N, &e_position, &e_orientation);
        }
        return Py_BuildValue("(iiii)", NONE_FITS, reaching, count, outside);
    }
    return answer(kept, found, n, ep, eo, count, outside);
}

static PyObject* tip_solve(TipObject* self, PyObject* const* args, Py_ssize_t nargs) {
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError,
                        "solve(T_goal, seed, all_solutions, position_tolerance, orientation_tolerance)");
        return nullptr;
    }
    Request R;
    PyObject* refusal;
    if (!parse_request(self, args, R, &refusal)) return refusal;
    // reach.beyond_reach: the goal's distance from the ball's centre
    double x = R.G[3] - self->centre[0], y = R.G[7] - self->centre[1], z = R.G[11] - self->centre[2];
    double distance = std::sqrt(x * x + y * y + z * z);
    if (distance > self->radius * (1.0 + BOUND_SLACK) + R.position_tolerance)
        return Py_BuildValue("(idd)", OUT_OF_REACH, distance, self->radius);
    double B_N_T[16], raw[MAX_CANDIDATES][6];           // F14: the goal for {N}
    if (self->plain)
        std::memcpy(B_N_T, R.G, sizeof(B_N_T));
    else
        compose(R.G, self->tip_inv, B_N_T);
    int count = self->owner->kernel->candidates(B_N_T, R.seed, raw);
    return rank_and_check(self, R, raw, count);
}

// rank(T_goal, seed, all_solutions, position_tolerance, orientation_tolerance, candidates): the
// same answer for candidates found elsewhere (a (k, 6) float64 array, k <= 32), e.g. another
// solver's; the bench uses it to time EAIK as a backend.
static PyObject* tip_rank(TipObject* self, PyObject* const* args, Py_ssize_t nargs) {
    Request R;
    PyObject* refusal;
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError, "rank(T_goal, seed, all_solutions, position_tolerance, "
                                         "orientation_tolerance, candidates)");
        return nullptr;
    }
    if (!parse_request(self, args, R, &refusal)) return refusal;
    Py_buffer view;
    if (PyObject_GetBuffer(args[5], &view, PyBUF_RECORDS_RO) != 0) return nullptr;
    bool ok = view.ndim == 2 && view.shape[1] == 6 && view.shape[0] <= MAX_CANDIDATES && view.itemsize == 8 &&
              view.format && std::strcmp(view.format, "d") == 0;
    int count = ok ? static_cast<int>(view.shape[0]) : 0;
    double raw[MAX_CANDIDATES][6];
    const Py_ssize_t row_stride = view.strides ? view.strides[0] : 48;   // NULL strides: C-contiguous
    const Py_ssize_t col_stride = view.strides ? view.strides[1] : 8;
    for (int i = 0; i < count; ++i)
        for (int j = 0; j < 6; ++j)
            std::memcpy(&raw[i][j], static_cast<const char*>(view.buf) + i * row_stride + j * col_stride, 8);
    PyBuffer_Release(&view);
    if (!ok) {
        PyErr_SetString(PyExc_ValueError, "rank: candidates must be a (k, 6) float64 array, k <= 32");
        return nullptr;
    }
    return rank_and_check(self, R, raw, count);
}

static PyMethodDef tip_methods[] = {
    {"solve", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(tip_solve)), METH_FASTCALL,
     "solve(T_goal, seed, all_solutions, position_tolerance, orientation_tolerance): see analytic_ik_solve.hpp."},
    {"rank", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(tip_rank)), METH_FASTCALL,
     "rank(T_goal, seed, all_solutions, position_tolerance, orientation_tolerance, candidates): "
     "solve's answer for given candidates."},
    {nullptr, nullptr, 0, nullptr}};
