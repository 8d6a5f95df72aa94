"""Run many mutmut mutants in one process (`./arm mutate … --recheck-only --in-process`).

mutmut's trampolines read MUTANT_UNDER_TEST on every call of a mutated function, so one process
can import the mutated tree once and run the chosen tests against mutant after mutant, as mutmut's
own forked run does, at a fraction of a fresh process per mutant. That is only sound for code
that runs at call time: a function the package calls while it is imported (see RECHECK_WHY in
mutate.py) keeps whatever the import built, so such mutants need fresh processes. To catch state
leaking from one mutant into the next, the unmutated tests run again every BASELINE_EVERY mutants;
if they fail, the mutants since the last good baseline are dropped (left for a rerun) and the run
stops with exit code 3.

    python tools/mutate_inprocess.py <run dir> <names.json> <test,stems,fastest,first> <out.json>

<out.json> ({mutant: "killed" | "survived"}) is written after every mutant and read back on a
restart, so an interrupted run resumes. A timeout (TIMEOUT_S) counts as killed, as in mutmut.
"""
import io
import json
import os
import signal
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

from test_files import test_file

BASELINE_EVERY = 20
TIMEOUT_S = 120


class _Timeout(Exception):
    pass


def _alarm(*_):
    raise _Timeout()


def run_tests(pytest, tests, mutant):
    """pytest's exit code with `mutant` active ("" = none), or "timeout"."""
    os.environ["MUTANT_UNDER_TEST"] = mutant
    signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(TIMEOUT_S)
    try:
        with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
            return pytest.main(["-x", "-q", "-p", "no:cacheprovider", "--rootdir=.", "-o", "addopts=",
                                *tests])
    except _Timeout:
        return "timeout"
    finally:
        signal.alarm(0)


def main(work, names_path, test_stems, out_path):
    work, out_path = Path(work).resolve(), Path(out_path).resolve()
    names = json.loads(Path(names_path).read_text())
    tests = [test_file(t) for t in test_stems.split(",")]
    done = json.loads(out_path.read_text()) if out_path.exists() else {}
    os.chdir(work / "mutants")
    sys.path.insert(0, str(work / "mutants"))
    import pytest

    if run_tests(pytest, tests, "") != 0:
        sys.exit("the unmutated tests fail in this tree: nothing to compare with")
    todo = [n for n in names if n not in done]
    since_baseline = []
    print(f"[mutate] in-process: {len(todo)} mutants", flush=True)
    for k, name in enumerate(todo):
        done[name] = "survived" if run_tests(pytest, tests, name) == 0 else "killed"
        since_baseline.append(name)
        out_path.write_text(json.dumps(done, indent=1))
        if len(since_baseline) == BASELINE_EVERY or k == len(todo) - 1:
            if run_tests(pytest, tests, "") != 0:
                for suspect in since_baseline:
                    done.pop(suspect, None)
                out_path.write_text(json.dumps(done, indent=1))
                print(f"[mutate] in-process: the baseline fails after {name}; {len(since_baseline)} "
                      "mutants dropped for a rerun", flush=True)
                sys.exit(3)
            since_baseline = []
            print(f"[mutate]   {k + 1}/{len(todo)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:5]))
