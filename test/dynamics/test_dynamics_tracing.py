"""The Newton–Euler tracer's edges (found by mutation testing, docs/mutation/arm_dynamics.md):
the snapping of the model's constants to 0 and ±1 (tolerance 1e-15 of the unit, or of the
array's scale for lengths) and the folding and compiling of a trace. Pure, no model needed."""
import numpy as np

from arm_dynamics._tracing import Tape, compile_trace
from arm_dynamics.newton_euler import _snapped


def test_snapping_is_relative_to_the_unit_or_to_the_array_s_scale():
    # lengths (unit 0): the tolerance is 1e-15 of the largest entry, here 1e-17
    np.testing.assert_array_equal(_snapped([0.01, 5e-18, 5e-16, -5e-18], 0.0), [0.01, 0.0, 5e-16, 0.0])
    # at a scale of exactly 1 the tolerance is 1e-15, and a strict bound: 1e-15 itself stays
    np.testing.assert_array_equal(_snapped([1.0, 1e-15, -1e-15, 9e-16], 0.0), [1.0, 1e-15, -1e-15, 0.0])
    # rotations (unit 1): 1e-15 whatever the scale, near 0 and near ±1
    snapped = _snapped([3.0, 2e-15, 1.0 - 4e-16, -(1.0 - 4e-16), 6e-17, 1.0 + 3e-15], 1.0)
    np.testing.assert_array_equal(snapped, [3.0, 2e-15, 1.0, -1.0, 0.0, 1.0 + 3e-15])
    # a copy as floats; empty and all-zero arrays come back as they are
    ints = np.array([1, 0])
    assert _snapped(ints, 1.0).dtype == float and ints.dtype != float
    assert _snapped(np.zeros(0), 0.0).shape == (0,)
    np.testing.assert_array_equal(_snapped(np.zeros(3), 0.0), np.zeros(3))


def test_a_trace_folds_trivial_arithmetic_and_records_a_term_once():
    tape = Tape()
    x, y = tape.inputs("x", 2)
    assert [tape.nodes[i] for i in (x.index, y.index)] == [("in", ("x0",)), ("in", ("x1",))]
    assert x * 0.0 == 0.0 and 0.0 * x == 0.0
    assert x * 1.0 is x and 1.0 * x is x and x + 0.0 is x and 0.0 + x is x and x - 0.0 is x
    negated = -x
    assert -negated is x and (x * -1.0) is (-x) and (-1.0 * x) is (-x) and (0.0 - x) is (-x)
    assert tape.nodes[(-x).index] == ("neg", (x,))
    assert tape.nodes[(x + -y).index] == ("-", (x, y)) and tape.nodes[(x - (-y)).index] == ("+", (x, y))
    count = len(tape.nodes)
    assert (x * y) is (x * y) and (x * 2.0) is (x * 2.0) is not (x * 3.0)
    assert len(tape.nodes) == count + 3          # x·y, x·2 and x·3, each once
    assert tape.nodes[(2.0 * x).index] == ("*", (2.0, x)) and tape.nodes[(x * 3.0).index] == ("*", (x, 3.0))
    assert tape.nodes[(x - 2.0).index] == ("-", (x, 2.0)) and tape.nodes[(2.0 + x).index] == ("+", (2.0, x))


def test_a_compiled_trace_is_straight_line_code_without_dead_terms():
    tape = Tape()
    x, y = tape.inputs("x", 2)
    (z,) = tape.inputs("z", 1)
    w = tape.inputs("w", 2)
    product = x * y
    dead = x * w[0] + 5.0          # not an output: neither computed nor unpacked
    outputs = [product + product * y, -x + y * -1.0, 2.0, x - (-y), z * 0.5 - 1.5]
    function, source = compile_trace(tape, outputs, [("xs", [x, y]), ("zs", [z]), ("ws", w)], "f")
    assert dead is not None and source == (
        "def f(xs, zs, ws):\n"
        "    x0, x1 = xs\n"
        "    z0, = zs\n"
        "    t5 = (x0 * x1)\n"
        "    t9 = (t5 + (t5 * x1))\n"
        "    t12 = ((-x0) - x1)\n"
        "    t13 = (x0 + x1)\n"
        "    t15 = ((z0 * 0.5) - 1.5)\n"
        "    return (t9, t12, 2.0, t13, t15,)\n")
    assert function([2.0, 3.0], [4.0], None) == (24.0, -5.0, 2.0, 5.0, 0.5)
    assert compile_trace(tape, [x * y], [("xs", [x, y])])[1].startswith("def traced(xs):\n")
