"""`./arm demo`: bring the whole suite up on the PUMA 560 and run one scripted task through its
real interfaces, then write a summary, plots, a Markdown report and the bag into one folder.

The suite runs as separate processes started by arm_bringup (sim_driver in the effort interface
with a contact plane, fk_publisher, robot_markers, ik_server, dynamics_server,
trajectory_server, bag_recorder; arm_controller in a second arm_bringup, so that it can be
restarted with a mass error in its model). The driver runs in lockstep by default: the run is
the same on a slow machine. Each step judges itself against a stated threshold; the exit code is
0 only if every step passed and every process stopped cleanly.

    ./arm demo                              # PUMA 560, into demo_output/
    ./arm demo --output /tmp/run --force    # replace what /tmp/run holds
    ./arm demo --robot config/robots/panda.yaml --realtime
    ./arm demo --view                       # live 3-D view in Foxglove, and <output>/view.mcap
"""
import argparse
import os
import shutil
import sys
import time

import yaml

from arm_control.demo.client import COUNTED, DemoClient, DemoError
from arm_control.demo.contact_steps import CONTACT_STEPS
from arm_control.demo.output import CONTROLLER_STATE, bag_step, write_outputs
from arm_control.demo.progress import Progress
from arm_control.demo.report import StepResult, summary_text
from arm_control.demo.script import LOCKSTEP_PERIOD, script_for, suite_parameters
from arm_control.demo.steps import FREE_SPACE_STEPS, step_ruckig
from arm_control.demo.suite import Suite
from arm_control.demo.view import ViewUnavailable, add_arguments, record_view, start_view
from arm_kinematics.robot_files import RobotDescriptionError, load_robot_source, resolve_robot_path

RECORDED = COUNTED + ("/joint_commands",)


class DemoRun:
    """What the steps share: the client, the model, the script and what the plots need."""

    def __init__(self, demo, model, script, suite):
        self.demo, self.model, self.script, self.suite = demo, model, script, suite
        self.record = {}

    def line_start(self):
        return self.script.lifted(0.06, shift=-0.04)


def step_mass_error(run):
    """The Ruckig move again, by a controller whose model has every mass +10 %."""
    demo = run.demo
    run.suite.stop_controller()
    run.record.setdefault("controller_stops", []).append(demo.last_controller_stamp_after_stop())
    run.record["t_reset"] = demo.now          # the tool path plot ends here (the joints jump back)
    demo.trigger("/sim_driver/reset")        # joints back to the start of the first move
    if demo.view is not None:
        demo.view.break_path()
    count = len(demo.controller_states)
    recorder = run.suite.recorder
    demo.spin_until(lambda: recorder.writers(CONTROLLER_STATE) == 0, 60.0,
                    "bag_recorder to see the controller gone")
    run.suite.start_controller(["-p", "model_mass_scale:=1.1"], "arm_controller (mass error)")
    # Its first states reach the recorder only once the recorder has matched it (they are counted
    # apart in the bag step); the move waits for that.
    demo.spin_until(lambda: recorder.writers(CONTROLLER_STATE) > 0
                    and len(demo.controller_states) > count + 20, 120.0, "the restarted controller, recorded")
    demo.wait_sim(0.3, "mass-error controller: holding")
    return step_ruckig(run, "Ruckig move, model masses +10 %", "mass_error")


STEPS = FREE_SPACE_STEPS + CONTACT_STEPS + (step_mass_error,)


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="arm demo", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    parser.add_argument("--robot", default="config/robots/puma560.yaml",
                        help="robot file: a YAML of config/robots, a URDF or a xacro (default: the PUMA 560)")
    parser.add_argument("--output", default="demo_output", help="folder for the summary, plots, report "
                        "and bag; must be empty or absent (default: demo_output)")
    parser.add_argument("--force", action="store_true", help="empty a non-empty --output folder first")
    parser.add_argument("--headless", action="store_true", help="no progress bar redrawn in place "
                        "(one plain line per step, for CI logs); the plots are files either way")
    time_mode = parser.add_mutually_exclusive_group()
    time_mode.add_argument("--lockstep", dest="time_mode", action="store_const", const="lockstep",
                           help="the driver advances one control period per command (default: "
                           "deterministic, however slow the machine)")
    time_mode.add_argument("--realtime", dest="time_mode", action="store_const", const="realtime",
                           help="the driver follows the wall clock")
    parser.set_defaults(time_mode="lockstep")
    add_arguments(parser)
    return parser.parse_args(argv)


def prepare_output(path, force):
    """The output folder, created; a non-empty one is refused unless --force (then emptied)."""
    path = os.path.abspath(path)
    if os.path.isdir(path) and os.listdir(path):
        if not force:
            raise SystemExit(f"arm demo: --output {path} is not empty; choose another folder or "
                             "add --force to replace its contents")
        shutil.rmtree(path)
    elif os.path.exists(path) and not os.path.isdir(path):
        raise SystemExit(f"arm demo: --output {path} exists and is not a folder")
    os.makedirs(os.path.join(path, "logs"), exist_ok=True)
    return path


def run_steps(run, progress):
    """Run every step live; [finish(data) -> StepResult] (a step that broke: a fixed result)."""
    finishers = []
    for i, step in enumerate(STEPS, 1):
        started = time.monotonic()
        try:
            outcome = step(run)
        except DemoError as e:
            outcome = StepResult(step.__name__.removeprefix("step_"), False, {}, str(e))
        finish = outcome if callable(outcome) else (lambda data, result=outcome: result)
        run.demo.catch_up()
        result = finish(run.demo)          # the live verdict; the summary's comes from the bag
        verdict = "pass" if result.passed else "FAIL"
        took = time.monotonic() - started
        progress.line(f"[{i:2d}/{len(STEPS)}] {result.title:<46s} {verdict}  ({took:.1f} s)"
                      + (f"  {result.detail}" if result.detail else ""))
        finishers.append(finish)
        if not result.passed and not result.figures:       # an interface broke: stop here
            break
    return finishers


def judged(finish, data):
    """finish(data), or a failed step saying what was missing (a truncated run, say)."""
    try:
        return finish(data)
    except (IndexError, KeyError, ValueError) as e:
        return StepResult(getattr(finish, "__qualname__", "step").split(".")[0].removeprefix("step_"),
                          False, {}, f"figures could not be computed: {e!r}")


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    started = time.monotonic()
    try:
        robot = str(resolve_robot_path(args.robot))
        model = load_robot_source(robot).model
    except RobotDescriptionError as e:
        print(f"arm demo: --robot: {e}", file=sys.stderr)
        return 2
    script = script_for(model)
    try:
        view = start_view(args, model, script)       # before the output folder: a clean refusal
    except ViewUnavailable as e:
        print(f"arm demo: {e}", file=sys.stderr)
        return 2
    out = prepare_output(args.output, args.force)
    params_file = os.path.join(out, "params.yaml")
    with open(params_file, "w", encoding="utf-8") as f:
        yaml.safe_dump(suite_parameters(model, script, args.time_mode), f, sort_keys=False)
    domain = int(os.environ.get("ROS_DOMAIN_ID") or 50 + os.getpid() % 50)
    progress = Progress(live=not args.headless and sys.stderr.isatty())
    progress.line(f"# arm_suite demo: {model.name} ({robot}), {args.time_mode}"
                  + (f" ({LOCKSTEP_PERIOD * 1e3:g} ms per cycle)" if args.time_mode == "lockstep" else "")
                  + f", ROS_DOMAIN_ID={domain} (localhost), output {out}")
    if view is not None:
        progress.line(record_view(view, out))
    suite = Suite(robot, params_file, out, domain)
    demo, run, finishers, results, interrupted = None, None, [], [], False
    try:
        suite.start(os.path.join(out, "bag"))
        demo = DemoClient(domain, suite.problem, progress)
        demo.view = view
        suite.wait_until_recording(demo, RECORDED)
        progress.line(f"suite up in {time.monotonic() - started:.1f} s: {', '.join(suite.nodes)} "
                      f"(logs in {os.path.join(out, 'logs')})")
        run = DemoRun(demo, model, script, suite)
        finishers = run_steps(run, progress)
    except DemoError as e:
        results.append(StepResult("bring-up", False, {}, str(e)))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        suite.stop_controller()
        received = {}
        if demo is not None:
            if run is not None:
                run.record.setdefault("controller_stops", []).append(demo.last_controller_stamp_after_stop())
            # Lockstep: no controller, no traffic. Give the recorder time to take what is queued.
            demo.pause(1.5)
            received = {topic: set(stamps) for topic, stamps in demo.stamps.items()}
            demo.close()
        codes = suite.stop()
        if view is not None:
            view.close()
    if interrupted:
        print("arm demo: interrupted; every node stopped", file=sys.stderr)
        return 130
    bag_result, recording = bag_step(os.path.join(out, "bag"), received,
                                     run.record.get("controller_stops", ()) if run else ())
    data = recording if recording is not None else demo
    results += [judged(finish, data) for finish in finishers] + [bag_result]
    if any(codes.values()):
        results.append(StepResult("clean shutdown", False, {}, ", ".join(
            f"{name} exit {code}" for name, code in codes.items() if code)))
    elapsed = time.monotonic() - started
    write_outputs(out, run.record if run else {}, results, data, model, script, args, elapsed)
    print("\n" + summary_text(results))
    passed = all(r.passed for r in results)
    print(f"\n{sum(r.passed for r in results)} of {len(results)} steps passed in {elapsed:.1f} s; "
          f"report: {os.path.join(out, 'report.md')}")
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
