// Tip.solve: solve_ik's closed-form path in one call (included by analytic_ik.cpp only).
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

static PyObject* tip_solve(TipObject* self, PyObject* const* args, Py_ssize_t nargs) {
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError,
                        "solve(T_goal, seed, all_solutions, position_tolerance, orientation_tolerance)");
        return nullptr;
    }
    const Kernel& K = *self->owner->kernel;
    const Chain& chain = K.chain;
    const int n = chain.n;
    double G[16], seed[6];
    if (!read_doubles(args[0], 2, 4, 4, G) || !chain.valid_transform(G)) return code_only(BAD_GOAL);
    if (args[1] == Py_None) {
        std::memcpy(seed, K.mid, sizeof(seed));
    } else {
        if (!read_doubles(args[1], 1, n, 1, seed)) return code_only(BAD_SEED);
        double sum = 0.0;
        for (int i = 0; i < n; ++i) sum += seed[i];
        if (!std::isfinite(sum)) return code_only(BAD_SEED);
    }
    int all_solutions = PyObject_IsTrue(args[2]);
    double position_tolerance = PyFloat_AsDouble(args[3]), orientation_tolerance = PyFloat_AsDouble(args[4]);
    if (all_solutions < 0 || PyErr_Occurred()) return nullptr;
    // reach.beyond_reach: the goal's distance from the ball's centre
    double x = G[3] - self->centre[0], y = G[7] - self->centre[1], z = G[11] - self->centre[2];
    double distance = std::sqrt(x * x + y * y + z * z);
    if (distance > self->radius * (1.0 + BOUND_SLACK) + position_tolerance)
        return Py_BuildValue("(idd)", OUT_OF_REACH, distance, self->radius);
    double B_N_T[16];                                   // F14: the goal for {N}
    if (self->plain)
        std::memcpy(B_N_T, G, sizeof(G));
    else
        compose(G, self->tip_inv, B_N_T);
    double raw[MAX_CANDIDATES][6];
    int count = K.candidates(B_N_T, seed, raw);
    if (count == 0) return code_only(NO_CANDIDATE);
    // wrap_into_limits, then a stable insertion sort by seed distance (ties keep their order)
    double wrapped[MAX_CANDIDATES][6], distances[MAX_CANDIDATES];
    int order[MAX_CANDIDATES], ranked = 0, outside = 0;
    for (int c = 0; c < count; ++c) {
        double d;
        if (!chain.wrap(raw[c], seed, wrapped[c], &d)) {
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
    // the FK check against both tolerances; with all_solutions, branches meeting at a singularity
    // (within the duplicate tolerance in every joint) count once, the nearest kept
    double kept[MAX_CANDIDATES][6], ep = INFINITY, eo = INFINITY, T_N[16], T_tip[16];
    double partial[MAX_CANDIDATES][7][12];            // the FK's partial products per candidate
    int found = 0, computed[MAX_CANDIDATES], n_computed = 0;
    for (int r = 0; r < ranked; ++r) {
        const double* q = wrapped[order[r]];
        if (all_solutions) {
            bool duplicate = false;
            for (int k = 0; k < found && !duplicate; ++k) {
                bool same = true;
                for (int j = 0; j < n && same; ++j) same = std::fabs(q[j] - kept[k][j]) <= K.duplicate;
                duplicate = same;
            }
            if (duplicate) continue;
        }
        // joints 1..depth equal to those of a candidate checked before: its partial product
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
        if (!self->plain) compose(T_N, self->tip, T_tip);
        double e_position, e_orientation;
        pose_errors(self->plain ? T_N : T_tip, G, &e_position, &e_orientation);
        if (e_position <= position_tolerance && e_orientation <= orientation_tolerance) {
            std::memcpy(kept[found], q, sizeof(kept[0]));
            if (found++ == 0) {
                ep = e_position;
                eo = e_orientation;
            }
            if (!all_solutions) break;
        }
    }
    if (found == 0) {
        int reaching = 0;                               // candidates that reach, ignoring the limits
        for (int c = 0; c < count; ++c) {
            chain.fk(raw[c], T_N);
            if (!self->plain) compose(T_N, self->tip, T_tip);
            double e_position, e_orientation;
            pose_errors(self->plain ? T_N : T_tip, G, &e_position, &e_orientation);
            reaching += e_position <= position_tolerance && e_orientation <= orientation_tolerance;
        }
        return Py_BuildValue("(iiii)", NONE_FITS, reaching, count, outside);
    }
    return answer(kept, found, n, ep, eo, count, outside);
}

static PyMethodDef tip_methods[] = {
    {"solve", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(tip_solve)), METH_FASTCALL,
     "solve(T_goal, seed, all_solutions, position_tolerance, orientation_tolerance): see analytic_ik_solve.hpp."},
    {nullptr, nullptr, 0, nullptr}};
