"""What `./arm demo` leaves behind: the summary table, the PNG plots and the Markdown report.

Pure (no ROS): the demo client collects time series from the live topics into the records
below, and this module turns them into files. matplotlib runs on its non-interactive Agg
backend, so the plots are written the same way on a headless CI machine as on a desktop.
"""
from dataclasses import dataclass, field

import numpy as np


@dataclass
class StepResult:
    """One scripted step of the demo: what it did, whether it passed, and its figures."""
    title: str
    passed: bool
    figures: dict = field(default_factory=dict)   # name -> (value, unit); printed in this order
    detail: str = ""                              # why it failed, or a remark
    threshold: str = ""                           # what it was judged against, e.g. "tracking RMS ≤ 0.001"


@dataclass
class Series:
    """A time series: t (s, shape (k,)) and values (shape (k,) or (k, m))."""
    t: np.ndarray
    values: np.ndarray

    @classmethod
    def from_lists(cls, t, values):
        return cls(np.asarray(t, dtype=float), np.asarray(values, dtype=float))


def format_figure(value, unit):
    if isinstance(value, (int, np.integer)):
        text = f"{value:d}"
    elif isinstance(value, float) and (value == 0.0 or 1e-3 <= abs(value) < 1e5):
        text = f"{value:.4g}"
    elif isinstance(value, float):
        text = f"{value:.3e}"
    else:
        text = str(value)
    return f"{text} {unit}".rstrip()


def summary_rows(steps):
    """Rows (step, result, threshold, figures) of the summary table, figures joined in their order."""
    return [(s.title, "pass" if s.passed else "FAIL", s.threshold,
             "; ".join(f"{k} {format_figure(*v)}" for k, v in s.figures.items())
             + (f" ({s.detail})" if s.detail else "")) for s in steps]


def summary_text(steps):
    """The summary table as aligned plain text, for the terminal."""
    rows = [("step", "result", "threshold", "figures")] + summary_rows(steps)
    w0, w1, w2 = (max(len(r[i]) for r in rows) for i in range(3))
    lines = [f"{a:<{w0}}  {b:<{w1}}  {c:<{w2}}  {d}" for a, b, c, d in rows]
    lines.insert(1, "-" * min(120, max(len(line) for line in lines)))
    return "\n".join(lines)


def markdown_report(title, steps, plots, context):
    """The report: the context lines, the summary table, then each plot with its caption.

    `plots` maps a PNG file name (relative to the report) to its caption; `context` is a list
    of (key, value) lines (robot, time mode, bag, machine)."""
    lines = [f"# {title}", ""]
    lines += [f"- **{key}**: {value}" for key, value in context]
    lines += ["", "| step | result | threshold | figures |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d.replace('|', '/')} |" for a, b, c, d in summary_rows(steps)]
    passed = sum(s.passed for s in steps)
    lines += ["", f"{passed} of {len(steps)} steps passed.", ""]
    for name, caption in plots.items():
        lines += [f"## {caption}", "", f"![{caption}]({name})", ""]
    return "\n".join(lines)


# ---- plots -------------------------------------------------------------------------------------
def _figure(rows=1, cols=1, **kwargs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt, plt.subplots(rows, cols, squeeze=False, **kwargs)


def plot_joint_tracking(path, joint_names, reference, measured, title):
    """Reference and measured position of every joint, with the error on a second axis."""
    n = len(joint_names)
    plt, (fig, axes) = _figure(n, 1, figsize=(8, 1.6 * n + 1), sharex=True)
    for i, name in enumerate(joint_names):
        ax = axes[i, 0]
        ax.plot(reference.t, reference.values[:, i], "--", lw=1.2, label="reference")
        ax.plot(measured.t, measured.values[:, i], lw=1.0, label="measured")
        ax.set_ylabel(f"{name}\n(rad | m)", fontsize=8)
        err = ax.twinx()
        err.plot(measured.t, (reference.values[:, i] - measured.values[:, i]) * 1e3, color="tab:red",
                 lw=0.6, alpha=0.7)
        err.set_ylabel("error (mrad | mm)", fontsize=7, color="tab:red")
        err.tick_params(labelsize=7, colors="tab:red")
    axes[0, 0].legend(fontsize=8, loc="upper right")
    axes[0, 0].set_title(title)
    axes[-1, 0].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_tool_path(path, tool_xyz, plane_point=None, plane_normal=None, lines=()):
    """The tool path in {B} (m) in 3D, the contact plane as a patch, straight-line targets dashed."""
    plt, (fig, _) = _figure(figsize=(7, 6))
    fig.clf()
    ax = fig.add_subplot(projection="3d")
    xyz = tool_xyz.values
    ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], lw=1.0, label="tool path")
    ax.scatter(*xyz[0], color="green", label="start")
    ax.scatter(*xyz[-1], color="black", label="end")
    for a, b in lines:
        ax.plot(*np.column_stack([a, b]), "--", color="tab:orange", lw=1.0)
    if plane_point is not None:
        n = np.asarray(plane_normal, float) / np.linalg.norm(plane_normal)
        u = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        span = 0.6 * max(np.ptp(xyz, axis=0).max(), 0.2)
        s, r = np.meshgrid([-span, span], [-span, span])
        centre = np.asarray(plane_point, float)
        centre = centre + np.dot(xyz.mean(axis=0) - centre, u) * u + np.dot(xyz.mean(axis=0) - centre, v) * v
        grid = centre[:, None, None] + u[:, None, None] * s + v[:, None, None] * r
        ax.plot_surface(grid[0], grid[1], grid[2], alpha=0.25, color="tab:gray")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("tool path in the base frame {B}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_force(path, measured, setpoint, title="contact force along the plane normal"):
    """Measured normal force against its set-point (N)."""
    plt, (fig, axes) = _figure(figsize=(8, 3.5))
    ax = axes[0, 0]
    ax.plot(setpoint.t, setpoint.values, "--", label="set-point f_d")
    ax.plot(measured.t, measured.values, lw=1.0, label="measured f")
    _finish_time_plot(plt, fig, ax, path, "force (N)", title)


def plot_error_comparison(path, errors, title="computed-torque tracking error"):
    """Norm of the joint error (rad) over time for each labelled run, on a log axis."""
    plt, (fig, axes) = _figure(figsize=(8, 3.5))
    ax = axes[0, 0]
    for label, series in errors.items():
        ax.semilogy(series.t, np.maximum(np.linalg.norm(np.atleast_2d(series.values.T).T, axis=1), 1e-12),
                    lw=1.0, label=label)
    _finish_time_plot(plt, fig, ax, path, "|e| (rad)", title)


def _finish_time_plot(plt, fig, ax, path, ylabel, title):
    """Labels, legend and the PNG of a one-axis plot over time."""
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
