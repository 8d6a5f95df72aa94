"""What `./arm demo` leaves in its output folder: the bag check, the plots, summary.txt,
summary.json (the figures, for scripts and the test) and report.md."""
import json
import os
import platform

import numpy as np

from arm_control.bag.metadata import BagError
from arm_control.bag.reader import BagReader
from arm_control.demo.data import CONTROLLER, Recording
from arm_control.demo.report import (
    Series,
    StepResult,
    markdown_report,
    plot_error_comparison,
    plot_force,
    plot_joint_tracking,
    plot_tool_path,
    summary_text,
)
from arm_control.demo.steps import judge

CONTROLLER_STATE = f"{CONTROLLER}/controller_state"


# A reliable writer that exits takes with it what its readers have not acknowledged yet; the
# controller is stopped (restart, end) while the lockstep loop runs, so the recorder, slower than
# the demo's client under load, can miss the last cycles before a stop. Those are counted apart.
UNACKNOWLEDGED_WINDOW_NS = 250_000_000


def explained_gaps(missing, recorded, stops=(), writer_starts=(-1,)):
    """Of the stamps (ns) of one topic missing from the bag, those DDS explains: (at a stop: in
    the last UNACKNOWLEDGED_WINDOW_NS before one of `stops`, the last state the demo had of a
    controller it stopped; before the match: after a writer start (`writer_starts`: the start of the
    count, -1, and for the controller its stops) and older than the first stamp the bag has after
    it, i.e. sent before the recorder had matched that writer; every topic is volatile). A gap
    after the first recorded stamp is neither: it is lost."""
    at_stop = {m for m in missing if any(0 <= stop - m < UNACKNOWLEDGED_WINDOW_NS for stop in stops)}
    before_match = set()
    for start in writer_starts:
        first = min((r for r in recorded if r > start), default=None)
        if first is not None:
            before_match |= {m for m in missing if start < m < first}
    return at_stop, before_match - at_stop


def bag_step(bag, received, controller_stops=()):
    """The bag, read back: every message the demo received on the counted topics (after the
    recorder had subscribed) must be in it, by stamp; those explained_gaps explains are
    reported, not failed. (StepResult, the bag's Recording | None)."""
    try:
        with BagReader(bag) as reader:
            counts = {topic: ch.message_count for topic, ch in reader.channels.items()}
        recording = Recording.from_bag(bag)
    except BagError as e:
        return StepResult("bag (bag_recorder)", False, {}, str(e)), None
    lost, at_stop, before_match = {}, 0, 0
    for topic, stamps in received.items():
        recorded = recording.stamps.get(topic, set())
        stops = controller_stops if topic == CONTROLLER_STATE else ()
        missing = stamps - recorded
        explained = explained_gaps(missing, recorded, stops, (-1, *stops))
        at_stop, before_match = at_stop + len(explained[0]), before_match + len(explained[1])
        lost[topic] = sorted(missing - explained[0] - explained[1])
    figures = {"messages recorded": (sum(counts.values()), ""), "topics": (len(counts), ""),
               **{f"recorded {topic}": (counts.get(topic, 0), "") for topic in received},
               "checked": (sum(len(s) for s in received.values()), ""),
               "lost": (sum(len(s) for s in lost.values()), ""),
               "unacknowledged at a controller stop": (at_stop, ""),
               "sent before the recorder matched the writer": (before_match, "")}
    detail = ", ".join(f"{topic}: {len(s)} lost ({s[0] * 1e-9:.3f}…{s[-1] * 1e-9:.3f} s)"
                       for topic, s in lost.items() if s)
    return judge("bag (bag_recorder)", "bag", figures, detail), recording


def _joined(parts, key):
    parts = [p[key] for p in parts if p]
    return Series(np.concatenate([p.t for p in parts]), np.concatenate([p.values for p in parts]))


def write_plots(out, record, data, model, script):
    """PNG plots of what the run recorded; {file: caption} of those written."""
    plots = {}
    moves = [record.get("exact"), record.get("via")]
    if any(moves):
        plot_joint_tracking(os.path.join(out, "joint_tracking.png"), model.joint_names,
                            _joined(moves, "reference"), _joined(moves, "measured"),
                            "Ruckig move and LSPB via path, computed torque")
        plots["joint_tracking.png"] = "Joint tracking (Ruckig move, then the LSPB via path)"
    if data is not None and data.tool_poses:
        t, xyz = data.tool_path()
        keep = t <= record.get("t_reset", np.inf) + 1e-9
        plot_tool_path(os.path.join(out, "tool_path.png"), Series(t[keep], xyz[keep]),
                       script.plane_point, script.plane_normal, list(record.get("lines", {}).values()))
        plots["tool_path.png"] = ("Tool path in {B} with the contact plane (dashed: straight-line targets), "
                                  "up to the controller restart")
    if record.get("force"):
        pieces = list(record["force"].values())
        measured, setpoint = (Series(np.concatenate([p[i].t for p in pieces]),
                                     np.concatenate([p[i].values for p in pieces])) for i in (0, 1))
        plot_force(os.path.join(out, "contact_force.png"), measured, setpoint,
                   "push on the plane: compliance (expected), force regulation, hybrid slide")
        plots["contact_force.png"] = "Contact force against its set-point"
    if record.get("exact") and record.get("mass_error"):
        plot_error_comparison(os.path.join(out, "ct_error_comparison.png"),
                              {"exact model": record["exact"]["error"],
                               "model masses +10 %": record["mass_error"]["error"]},
                              "computed-torque tracking error |e|, same Ruckig move")
        plots["ct_error_comparison.png"] = "Computed-torque error with and without model error"
    return plots


def write_outputs(out, record, results, data, model, script, args, elapsed):
    plots = write_plots(out, record, data, model, script)
    with open(os.path.join(out, "summary.txt"), "w", encoding="utf-8") as f:
        f.write(summary_text(results) + "\n")
    with open(os.path.join(out, "summary.json"), "w", encoding="utf-8") as f:
        json.dump({"passed": all(r.passed for r in results), "elapsed_s": elapsed,
                   "time_mode": args.time_mode, "robot": model.name, "plots": list(plots),
                   "steps": [{**{k: getattr(r, k) for k in ("title", "passed", "detail", "threshold")},
                              "figures": {k: [_plain(v), u] for k, (v, u) in r.figures.items()}}
                             for r in results]}, f, indent=1)
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    context = [("robot", f"{model.name} ({args.robot})"), ("time", args.time_mode),
               ("run time", f"{elapsed:.1f} s (wall, bring-up to shutdown)"),
               ("bag", "`bag/` (MCAP, rosbag2 layout: `arm-bag info bag`)"),
               ("parameters", "`params.yaml` (sim_driver, arm_controller)"),
               ("machine", f"{platform.node()}, {os.cpu_count()} cores, load {load}")]
    with open(os.path.join(out, "report.md"), "w", encoding="utf-8") as f:
        f.write(markdown_report("arm_suite demo", results, plots, context))


def _plain(value):
    return value.item() if isinstance(value, np.generic) else value
