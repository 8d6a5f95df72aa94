"""Mutation testing of the pure packages with mutmut (run by `./arm mutate [target] [file]`).

Each target is mutated in its own scratch copy of the tree, build/mutate/<target>/, so the
worktree is never touched and the mutmut configuration (a [mutmut] section in setup.cfg, which
mutmut reads from its working directory) does not have to live in the project's own files.
Every target gets a fast test selection: the pure test files of that package (no doctests, see
write_scratch; no ROS node tests). mutmut then runs, per mutant, only the tests that called the
mutated function (it records that in a first, unmutated run) and stops at the first failure.

    ./arm mutate                          every target, one after the other
    ./arm mutate arm_dynamics             one target
    ./arm mutate arm_dynamics actuator    one file of a target (arm_dynamics/actuator.py)
    ./arm mutate arm_dynamics inertia,lagrange   several files of a target
    ./arm mutate arm_control.controllers --resume   continue an interrupted run
    ./arm mutate arm_control.controllers --recheck-only --not-checked --tests a,b
                                          finish an interrupted run in fresh processes with a
                                          fast-first test selection (see recheck)

The summary (killed / survived / timeout per file) is printed and written to
build/mutate/<target>/summary.txt, with the diff of every surviving mutant in survivors.txt.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

from test_files import test_file

ROOT = Path(__file__).resolve().parent.parent
VENV_PYTHON = ROOT / ".venv-mutate" / "bin" / "python"
MUTMUT = ROOT / ".venv-mutate" / "bin" / "mutmut"

# Pure test files per target: fast, no ROS, and between them they cite every formula row of
# the package (docs/formulas.md).
KINEMATICS_TESTS = ["test_rotations", "test_quaternions", "test_model", "test_jacobian", "test_statics",
                    "test_ik_analytic", "test_ik_numeric", "test_fk_pinocchio", "test_urdf",
                    "test_robot_files", "test_robot_description_errors", "test_ik_native",
                    "test_ik_parallel", "test_native_chain", "test_native_kernels", "test_to_urdf",
                    "test_rotations_contracts", "test_velocities_contracts", "test_fast_kinematics_contracts",
                    "test_model_contracts", "test_model_frames_contracts", "test_pinocchio_model_contracts",
                    "test_joint_limits_contracts", "test_robot_description_fields", "test_native_mutants",
                    "test_urdf_contracts", "test_ik_goals_contracts"]
DYNAMICS_TESTS = ["test_accelerations", "test_actuator", "test_dynamics_pinocchio", "test_inertia",
                  "test_lagrange", "test_newton_euler", "test_dynamics_terms", "test_dynamics_bad_input",
                  "test_dynamics_messages", "test_dynamics_tracing", "test_dynamics_frames",
                  "test_dynamics_tolerances"]
TRAJECTORY_TESTS = ["test_trajectory_cartesian", "test_trajectory_lspb", "test_trajectory_planner",
                    "test_trajectory_polynomial", "test_trajectory_ruckig", "test_trajectory_contracts",
                    "test_trajectory_cartesian_contracts", "test_trajectory_cartesian_failures",
                    "test_trajectory_polynomial_contracts", "test_trajectory_lspb_contracts",
                    "test_trajectory_lspb_roundoff", "test_trajectory_via_points_contracts",
                    "test_trajectory_planner_contracts", "test_trajectory_planner_durations",
                    "test_trajectory_ruckig_contracts", "test_trajectory_ruckig_waypoints"]
# The control laws' pure tests (closed loops on the pure simulator; test_closed_loop_force is a
# ROS node test and is left out) and the trajectory execution that drives computed torque.
CONTROLLER_TESTS = ["test_controllers_joint", "test_controllers_cartesian", "test_controllers_force",
                    "test_arm_controller_trajectory", "test_controllers_contracts",
                    "test_controllers_outputs", "test_controllers_inputs"]
TARGETS = {
    # target: (source path mutated, test files, doctest paths)
    "arm_kinematics": ("arm_kinematics", KINEMATICS_TESTS, ["arm_kinematics"]),
    "arm_dynamics": ("arm_dynamics", DYNAMICS_TESTS, ["arm_dynamics"]),
    "arm_control.trajectory": ("arm_control/trajectory", TRAJECTORY_TESTS, ["arm_control/trajectory"]),
    "arm_control.controllers": ("arm_control/controllers", CONTROLLER_TESTS, ["arm_control/controllers"]),
    "arm_control.simulation": ("arm_control/simulation.py", ["test_simulation"],
                               ["arm_control/simulation.py"]),
}
PACKAGES = ["arm_kinematics", "arm_dynamics", "arm_control"]
# ROS adapters are not pure code: they are neither mutated nor imported (no rclpy here).
NOT_MUTATED = ["*/nodes/*"]


def work_dir(target, only_file):
    return ROOT / "build" / "mutate" / (f"{target}-{only_file}" if only_file else target)


def write_scratch(target, only_file):
    source, tests, doctests = TARGETS[target]
    work = work_dir(target, only_file)
    # mutants/ keeps mutmut's cached results; a fresh copy of the sources invalidates them.
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info")
    for name in PACKAGES + ["test", "config"]:
        shutil.copytree(ROOT / name, work / name, ignore=ignore)
    shutil.copy(ROOT / "pyproject.toml", work / "pyproject.toml")
    # No doctests: mutmut copies each function once per mutant, docstring and all, so the
    # mutated files hold hundreds of copies of every doctest (all testing the trampoline).
    del doctests
    selection = [test_file(t) for t in tests]
    other = [p for p in PACKAGES + ["config"] if not source.startswith(p)]
    if source.startswith("arm_control/"):
        # arm_control is copied whole except the mutated part (mutmut copies that itself).
        other += [str(p.relative_to(ROOT)) for p in (ROOT / "arm_control").iterdir()
                  if p.name != "__pycache__" and not source.startswith(str(p.relative_to(ROOT)))]
    # one file, or several separated by commas (a target run file by file, or a part of it)
    only = [f"{source}/{f}.py" for f in only_file.split(",")] if only_file else []
    lines = ["[mutmut]", f"source_paths = {source}", "also_copy =", *[f"    {p}" for p in other],
             "do_not_mutate =", *[f"    {p}" for p in NOT_MUTATED],
             "pytest_add_cli_args_test_selection =", *[f"    {a}" for a in selection],
             "timeout_multiplier = 10.0", "use_git_change_detection = false"]
    if only:
        lines += ["only_mutate =", *[f"    {p}" for p in only]]
    (work / "setup.cfg").write_text("\n".join(lines) + "\n")
    return work


def mutmut_statuses(work):
    """{mutant name: mutmut's status} of the run in `work`."""
    out = subprocess.run([str(MUTMUT), "results", "--all", "true"], cwd=work, capture_output=True,
                         text=True)
    statuses = {}
    for line in out.stdout.splitlines():
        name, _, status = line.strip().rpartition(": ")
        if name:
            statuses[name] = status
    return statuses


def recheck(work, target, max_children, match="", sample=0, tests=(), statuses=("survived",),
            in_process=False):
    """Run survivors again in a fresh process with their file's tests (see RECHECK_WHY):
    all of them, or those whose name contains `match`, or a seeded sample of `sample`.

    `tests` (test file stems, run in this order, fastest first, copied fresh from the worktree's
    test/) replaces the file's tests: new tests checked against the last run's survivors, or
    the mutants an interrupted run left `not checked` (statuses=("not checked",)) run with a
    fast selection first. A mutant is killed when a test fails, as in mutmut."""
    import random
    from concurrent.futures import ThreadPoolExecutor

    source, own_tests, _ = TARGETS[target]
    chosen, tests = list(tests), own_tests
    done_path = work / "recheck.json"
    done = json.loads(done_path.read_text()) if done_path.exists() else {}
    # a survivor is mutmut's, or one an earlier recheck of a `not checked` mutant let survive
    todo = [n for n, s in mutmut_statuses(work).items()
            if (s in statuses or (s in ("not checked", "no tests") and done.get(n) == "survived"))
            and done.get(n) != "killed" and (chosen or n not in done)
            and any(m in n for m in match.split(","))]
    for t in chosen:
        shutil.copy(ROOT / test_file(t), work / "mutants" / test_file(t))
    if sample and sample < len(todo):
        todo = sorted(random.Random(14).sample(todo, sample))
    where = "in one process" if in_process and chosen else "in fresh processes"
    print(f"[mutate] {target}: rechecking {len(todo)} survivors {where}", flush=True)

    def one(name):
        path = _file_of(name)
        stem = Path(path).stem
        # the test files named after the module or naming it as a word (planner, not ruckig_planner)
        own = [test_file(t) for t in tests
               if stem in t or re.search(rf"\b{stem}\b", (ROOT / test_file(t)).read_text())]
        own = own or [test_file(t) for t in tests]
        if chosen:
            own = [test_file(t) for t in chosen]
        env = dict(os.environ, MUTANT_UNDER_TEST=name, PYTHONDONTWRITEBYTECODE="1", OMP_NUM_THREADS="1")
        cmd = [str(VENV_PYTHON), "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "--rootdir=.",
               "-o", "addopts=", *own]
        try:
            code = subprocess.run(cmd, cwd=work / "mutants", env=env, capture_output=True,
                                  timeout=600).returncode
        except subprocess.TimeoutExpired:
            code = "timeout"
        return name, "survived" if code == 0 else "killed"

    if in_process and chosen:
        # one process for all (tools/mutate_inprocess.py): only for code that runs at call time
        names, results = work / "inprocess_todo.json", work / "recheck_inprocess.json"
        names.write_text(json.dumps(todo))
        subprocess.run([str(VENV_PYTHON), str(ROOT / "tools" / "mutate_inprocess.py"), str(work), str(names),
                        ",".join(chosen), str(results)], env=dict(os.environ, PYTHONDONTWRITEBYTECODE="1",
                                                                  OMP_NUM_THREADS="1"))
        if results.exists():
            done.update(json.loads(results.read_text()))
        done_path.write_text(json.dumps(done, indent=1))
        return
    with ThreadPoolExecutor(max_children) as pool:
        for k, (name, status) in enumerate(pool.map(one, todo)):
            done[name] = status
            done_path.write_text(json.dumps(done, indent=1))      # an interrupted recheck keeps its results
            if k % 20 == 0 or k == len(todo) - 1:
                print(f"[mutate]   {k + 1}/{len(todo)} rechecked", flush=True)
    done_path.write_text(json.dumps(done, indent=1))


# mutmut runs each mutant only with the tests that called the mutated function in its first,
# unmutated run, in a process forked after the modules were imported. A function called while
# a module is imported (planner's method table builds closures with _point_to_point("cubic"))
# is attributed to whichever test imported first, and its mutant never reaches the closure the
# tests call. So every survivor is run once more in a fresh process, MUTANT_UNDER_TEST set
# before the import, with all the tests that use its file; only what survives that counts.
RECHECK_WHY = "killed when rerun in a fresh process (mutmut's forked run could not reach it)"


def summarise(work, target):
    """Count mutant outcomes per source file from mutmut's results and the recheck."""
    counts = defaultdict(Counter)
    survivors = []
    rechecked_path = work / "recheck.json"
    rechecked = json.loads(rechecked_path.read_text()) if rechecked_path.exists() else {}
    for name, status in mutmut_statuses(work).items():
        if status in ("survived", "not checked", "no tests") and name in rechecked:
            status = rechecked[name]
        counts[_file_of(name)][status] += 1
        if status == "survived":
            survivors.append(name)
    report = [f"mutation results of {target} ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})"]
    total = Counter()
    for path in sorted(counts):
        c = counts[path]
        total += c
        report.append(f"  {path}: " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
    report.append("  total: " + ", ".join(f"{k} {v}" for k, v in sorted(total.items())))
    # a timeout or a crash of the mutant counts as killed; "no tests" as not killed
    killed = total["killed"] + total["timeout"] + total["segfault"]
    n = sum(total.values()) - total["not checked"]
    if n:
        report.append(f"  score (killed / checked): {killed}/{n} = {100.0 * killed / n:.1f}%")
    shown = mutant_diffs(work, survivors)
    classes = Counter(classify(diff) for _, diff in shown)
    report.append("  survivors by class (from the diff; see SURVIVOR_CLASSES):")
    for key, why in SURVIVOR_CLASSES:
        report.append(f"    {key}: {classes[key]}  ({why})")
    likely_equivalent = classes["dtype"] + classes["strict"]
    if n:
        report.append(f"  score without the likely-equivalent classes: {killed}/{n - likely_equivalent} = "
                      f"{100.0 * killed / max(1, n - likely_equivalent):.1f}%")
    text = "\n".join(report)
    (work / "summary.txt").write_text(text + "\n")
    rows = ["| mutant | class | line before → after |", "|---|---|---|"]
    for name, diff in shown:
        lines = diff.splitlines()
        before = [ln[1:].strip() for ln in lines if ln.startswith("-") and not ln.startswith("---")]
        after = [ln[1:].strip() for ln in lines if ln.startswith("+") and not ln.startswith("+++")]
        change = f"`{' '.join(before)[:100]}` → `{' '.join(after)[:100]}`".replace("|", "\\|")
        rows.append(f"| {name.split('__mutmut_')[0].split('.')[-1]}#{name.split('__mutmut_')[-1]} "
                    f"({_file_of(name)}) | {classify(diff)} | {change} |")
    (work / "survivors.md").write_text("\n".join(rows) + "\n")
    diffs = [f"===== {name} [{classify(diff)}]\n{diff}" for name, diff in shown]
    (work / "survivors.txt").write_text("\n".join(diffs))
    (work / "survivors.json").write_text(json.dumps(survivors, indent=1))
    return text


# Survivors sorted by what the change touches, from the diff alone (a first sort for the
# report, not a proof: each class says why such a mutant usually cannot be seen).
SURVIVOR_CLASSES = [
    ("dtype", "dtype=float dropped: equivalent for the float input the callers pass"),
    ("strict", "zip(strict=) changed: equivalent, the lengths are equal by construction"),
    ("message", "error message text changed: the tests match the message only in part"),
    ("names", "joint names dropped from a call: they only appear in error messages"),
    ("other", "arithmetic, comparison, constant or argument: a hole unless shown equivalent"),
]


def classify(diff):
    removed = [line[1:] for line in diff.splitlines() if line.startswith("-") and not line.startswith("---")]
    added = [line[1:] for line in diff.splitlines() if line.startswith("+") and not line.startswith("+++")]
    old, new = " ".join(removed), " ".join(added)

    def without(pattern, text):
        return re.sub(pattern, "", text).replace(" ", "").replace(",)", ")")

    # only the keyword itself changed (dropped, or set to None/False): the rest is identical
    if "dtype=" in old and without(r",?\s*dtype=\w+", old) == without(r",?\s*dtype=\w+", new):
        return "dtype"
    if "strict=" in old and without(r",?\s*strict=\w+", old) == without(r",?\s*strict=\w+", new):
        return "strict"
    if "XX" in new or (new.lower() == old.lower() and new != old) or (
            ("raise " in old or "Error(" in old) and "(None)" in new):
        return "message"
    if "names" in old and ("names" not in new or "None" in new):
        return "names"
    return "other"


def mutant_diffs(work, names):
    """(name, unified diff) of each mutant, from mutmut's own code (one process, not one each)."""
    old = os.getcwd()
    os.chdir(work)     # mutmut reads its configuration from the working directory
    try:
        import mutmut.configuration

        mutmut.configuration.reset_config()
        import mutmut.__main__ as mm

        out = []
        for name in names:
            try:
                out.append((name, mm.get_diff_for_mutant(name, path=mm.find_mutant(name).path)))
            except Exception as e:   # noqa: BLE001 - a diff we cannot show is reported, not fatal
                out.append((name, f"(no diff: {e})"))
        return out
    finally:
        os.chdir(old)


def _file_of(mutant_name):
    # arm_kinematics.rotations.x_rot__mutmut_3 / arm_kinematics.model.xǁRobotModelǁfk__mutmut_1
    dotted = mutant_name.split("__mutmut_")[0].rsplit(".", 1)[0]
    return dotted.replace(".", "/") + ".py"


def run(target, only_file, max_children, resume=False, fresh_recheck=True):
    work = work_dir(target, only_file)
    if not (resume and (work / "mutants").is_dir()):
        work = write_scratch(target, only_file)
    return run_in(work, target, max_children, fresh_recheck)


def run_in(work, target, max_children, fresh_recheck=True):
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    env.pop("VIRTUAL_ENV", None)
    start = time.monotonic()
    cmd = [str(MUTMUT), "run", "--max-children", str(max_children)]
    print(f"[mutate] {target}: {' '.join(cmd)} in {work} (progress: mutmut.log)", flush=True)
    # mutmut draws a progress spinner; keep it out of the terminal, in mutmut.log.
    with open(work / "mutmut.log", "w") as log:
        code = subprocess.run(cmd, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT).returncode
    print(f"[mutate] {target}: mutmut exit {code} after {time.monotonic() - start:.0f} s", flush=True)
    if fresh_recheck:
        recheck(work, target, max_children)
    print(summarise(work, target), flush=True)
    return code


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["arm_kinematics._native"]:      # the C++ kernels: mutmut cannot mutate C++
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import mutate_native
        return mutate_native.main(argv[1:])
    parser = argparse.ArgumentParser(prog="./arm mutate", description=__doc__.split("\n")[0])
    parser.add_argument("target", nargs="?", choices=sorted(TARGETS) + ["arm_kinematics._native"],
                        help="package to mutate (all if omitted)")
    parser.add_argument("file", nargs="?", help="one module of the target, e.g. actuator, or several: a,b")
    parser.add_argument("--max-children", type=int, default=2,
                        help="parallel mutant runs (2 cores shared here: never more than 2)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the last (interrupted) run of the target: mutmut skips the "
                             "mutants it has a result for (the sources must not have changed)")
    parser.add_argument("--no-recheck", action="store_true",
                        help="do not rerun the survivors in fresh processes (RECHECK_WHY) at the end; "
                             "for code with nothing built at import time")
    parser.add_argument("--summary", action="store_true",
                        help="only summarise the last (possibly interrupted) run, do not mutate")
    parser.add_argument("--recheck-only", action="store_true",
                        help="only rerun the last run's survivors in fresh processes, then summarise")
    parser.add_argument("--match", default="",
                        help="recheck only survivors whose name contains this (or one of several: a,b)")
    parser.add_argument("--sample", type=int, default=0, help="recheck only a seeded sample of this many")
    parser.add_argument("--tests", default="",
                        help="recheck with these test files (comma-separated stems, fastest first)")
    parser.add_argument("--in-process", action="store_true",
                        help="recheck in one process (tools/mutate_inprocess.py; with --tests): for code "
                             "that runs at call time only, not for functions called at import")
    parser.add_argument("--not-checked", action="store_true",
                        help="recheck the mutants the last run left not checked (with --tests)")
    args = parser.parse_args(argv)
    if not MUTMUT.exists():
        sys.exit(f"{MUTMUT} is missing: ./arm mutate creates it")
    targets = [args.target] if args.target else list(TARGETS)
    if args.summary:
        for t in targets:
            work = work_dir(t, args.file)
            print(summarise(work, t) if (work / "mutants").is_dir() else f"{t}: no run in {work}")
        return 0
    if args.recheck_only:
        for t in targets:
            work = work_dir(t, args.file)
            tests = [x for x in args.tests.split(",") if x]
            # with chosen tests, the mutants no test of the run reached are rechecked too
            statuses = ("survived", "no tests") if tests else ("survived",)
            if args.not_checked:
                statuses = ("not checked",)
            recheck(work, t, min(args.max_children, 2), args.match, args.sample, tests, statuses,
                    args.in_process)
            print(summarise(work, t), flush=True)
        return 0
    max_children = min(args.max_children, 2)
    codes = [run(t, args.file, max_children, args.resume, not args.no_recheck) for t in targets]
    return max(codes)


if __name__ == "__main__":
    sys.exit(main())
