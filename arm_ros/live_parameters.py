"""Run-time parameter changes that act: checked first, then applied to the running node.

rclpy already refuses a wrong type, a value outside a declared range and a read-only
parameter. What it cannot know: the choices of a string parameter, that NaN or ±inf is no
value for a parameter declared without a range, and relations between parameters (a default
above its own cap). Those are refused here with a reason naming the parameter; a set that
passes is applied through `apply(values)` once rclpy has stored it, so the value read back is
the value that acts (a node that reads its parameters only at start-up would accept a change
and ignore it).
"""
import math

from rcl_interfaces.msg import SetParametersResult


def follow_parameters(node, table, apply, check=None):
    """Make the parameters of `table` (Parameter rows) act at run time on `node`.

    apply(values): called after every successful set with {name: value} of every parameter of
        the table (the new values merged into the current ones).
    check(values): optional; the same mapping before the set; returns None or the reason (a
        string naming the parameter) to refuse the whole set.
    Parameters outside the table (rclpy's own, e.g. use_sim_time) are left to rclpy.
    """
    rows = {p.name: p for p in table}

    def current():
        return {name: node.get_parameter(name).value for name in rows}

    def on_set(parameters):
        values = current()
        for parameter in parameters:
            row = rows.get(parameter.name)
            if row is None:
                continue
            value = parameter.value
            reason = _row_problem(row, value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            values[parameter.name] = value
        reason = check(values) if check is not None else None
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def after_set(parameters):
        if any(p.name in rows for p in parameters):
            apply(current())

    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(after_set)


def _row_problem(row, value):
    if row.choices and value not in row.choices:
        return f"{row.name}: must be one of {', '.join(row.choices)}, got {value!r}"
    if isinstance(value, float) and not math.isfinite(value):
        return f"{row.name}: must be a finite number, got {value!r}"
    return None
