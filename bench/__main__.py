"""Run the benchmarks: `./arm bench` (all) or `./arm bench kinematics ik` (by name).

Benchmarks print figures side by side with a reference (Pinocchio, Ruckig, EAIK, the Robotics
Toolbox) measured in the same run, and mark each against its target; they never pass or fail
on time. `peers` runs in its own venv (.venv-bench, created or refreshed here from
bench/requirements-peers.txt) so that the runtime .venv does not grow.
"""
import hashlib
import importlib
import os
import pathlib
import subprocess
import sys
import time

from bench.marks import machine_line

ROOT = pathlib.Path(__file__).resolve().parent.parent
BENCH_VENV = ROOT / ".venv-bench"
PEER_REQUIREMENTS = ROOT / "bench" / "requirements-peers.txt"


def bench_python():
    """.venv-bench/bin/python, created (or re-installed when the requirements changed) first."""
    python = BENCH_VENV / "bin" / "python"
    stamp = BENCH_VENV / ".requirements-sha256"
    want = hashlib.sha256(PEER_REQUIREMENTS.read_bytes()).hexdigest()
    if python.exists() and stamp.exists() and stamp.read_text() == want:
        return python
    print(f"# creating {BENCH_VENV.name} for the peers ({PEER_REQUIREMENTS.name})", flush=True)
    base = getattr(sys, "_base_executable", sys.executable)
    subprocess.run([base, "-m", "venv", str(BENCH_VENV)], check=True)
    pip = subprocess.run([str(python), "-m", "pip", "install", "--disable-pip-version-check", "-q",
                          "-r", str(PEER_REQUIREMENTS)], stderr=subprocess.PIPE, text=True)
    if pip.returncode:
        sys.stderr.write(pip.stderr)
        raise SystemExit(f"installing the peers into {BENCH_VENV} failed")
    stamp.write_text(want)
    return python


def in_bench_venv():
    return pathlib.Path(sys.prefix).resolve() == BENCH_VENV.resolve()


# Run only when named: the soak takes 30 minutes by default.
ON_REQUEST = ("soak",)


def main(names):
    here = pathlib.Path(__file__).parent
    available = sorted(p.stem[len("bench_"):] for p in here.glob("bench_*.py"))
    chosen = names or [n for n in available if n not in ON_REQUEST]
    unknown = [n for n in chosen if n not in available]
    if unknown:
        print(f"unknown benchmark(s) {', '.join(unknown)}; available: {', '.join(available)}")
        return 2
    print(f"# arm_suite benchmarks, {time.strftime('%Y-%m-%d %H:%M')}")
    print(f"# {machine_line()}")
    for name in chosen:
        print(f"## {name}")
        sys.stdout.flush()
        if name == "peers" and not in_bench_venv():
            env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get(
                "PYTHONPATH")])))
            code = subprocess.run([str(bench_python()), "-c", "import bench.bench_peers as b; b.run()"],
                                  cwd=ROOT, env=env).returncode
            if code:
                print(f"peers: failed (exit {code})")
            continue
        importlib.import_module(f"bench.bench_{name}").run()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
