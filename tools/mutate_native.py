"""Mutation testing of the C++ kernels, arm_kinematics/_native (mutmut cannot mutate C++).

Each mutant is one token of one .cpp/.hpp changed (comments, string and character literals,
preprocessor lines skipped); its id is file:line:col:operator, the list of all mutants is
deterministic, and a run takes a seeded sample of it (or all). Per mutant, in one scratch copy
of the tree (build/mutate/native/tree): patch the file, compile the extension(s) that include it
with setup.py's flags, drop the .so into the scratch's arm_kinematics/_native/, run the kernel's
tests fastest-first with `pytest -x`, then put the source and the unmutated .so back.

    ./arm mutate arm_kinematics._native                 a seeded sample of 300 mutants
    ./arm mutate arm_kinematics._native --all --files chain_math.hpp
    ./arm mutate arm_kinematics._native --resume        continue (results.json keeps each result)
    ./arm mutate arm_kinematics._native --recheck-survivors   the survivors again, on the current tests
    ./arm mutate arm_kinematics._native --summary

A compile error is "not compiled" (not counted); a failing test, a crash or a timeout (5x the
unmutated run) is "killed". Score = killed / compiled.
"""
import argparse
import json
import math
import random
import re
import shutil
import subprocess
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

from test_files import test_file

ROOT = Path(__file__).resolve().parent.parent
PYTHON = ROOT / ".venv-mutate" / "bin" / "python"   # numpy, pinocchio, pytest; no arm_suite installed
WORK = ROOT / "build" / "mutate" / "native"
SCRATCH = WORK / "tree"
NATIVE = "arm_kinematics/_native"
SEED = 14
# Tests per extension, fastest first (each file's unmutated time on this machine in the comment).
TESTS = {
    "chain": ["test_native_kernels", "test_native_chain",  # 1.3 s
              "test_native_mutants", "test_model", "test_ik_numeric", "test_jacobian",  # 1, 1.4, 2.9 s
              "test_ik_analytic", "test_fk_pinocchio", "test_ik_native"],            # 2.5, 9.9, 13.5 s
    "analytic_ik": ["test_native_kernels", "test_ik_parallel", "test_native_mutants",  # 1.4 s
                    "test_ik_analytic", "test_ik_native"],                          # 2.5, 13.5 s
}

# ---- tokens ---------------------------------------------------------------------------------
OPERATORS = sorted("<<= >>= ++ -- -> += -= *= /= %= &= |= ^= == != <= >= && || << >> :: "
                   "+ - * / % < > = ! ~ & | ^ ? : ; , . ( ) [ ] { }".split(), key=len, reverse=True)
NUMBER = re.compile(r"(0[xX][0-9a-fA-F]+|(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?)([uUlLfF]*)")
IDENT = re.compile(r"[A-Za-z_]\w*")
TYPES = {"double", "int", "float", "char", "bool", "void", "auto", "const", "size_t", "Py_ssize_t",
         "PyObject", "PyTypeObject", "PyArrayObject", "PyModuleDef", "PyMethodDef", "npy_intp", "long",
         "unsigned", "static", "uint64_t", "int64_t"}
KEYWORDS = {"return", "case", "else", "do", "throw", "sizeof"}   # an operand does not end there


def tokens(text):
    """[(kind, text, offset)] of the code: no comments, literals of text, preprocessor lines."""
    out, i, n, line_start = [], 0, len(text), True
    while i < n:
        c = text[i]
        if c == "\n":
            line_start, i = True, i + 1
        elif c.isspace():
            i += 1
        elif line_start and c == "#":            # a preprocessor line, with its continuations
            while i < n and (text[i] != "\n" or text[i - 1] == "\\"):
                i += 1
        elif text.startswith("//", i):
            i = text.find("\n", i) if "\n" in text[i:] else n
        elif text.startswith("/*", i):
            i = text.index("*/", i) + 2
        elif c in "\"'":
            j = i + 1
            while text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(("literal", text[i:j + 1], i))
            i, line_start = j + 1, False
        else:
            line_start = False
            m = NUMBER.match(text, i) if c.isdigit() or (c == "." and text[i + 1:i + 2].isdigit()) else None
            m = m or IDENT.match(text, i)
            if m:
                kind = "number" if m.re is NUMBER else "ident"
                out.append((kind, m.group(0), i))
                i = m.end()
                continue
            op = next(o for o in OPERATORS if text.startswith(o, i))
            out.append(("op", op, i))
            i += len(op)
    return out


def template_brackets(toks):
    """Indices of < > that open/close template arguments (std::vector<double>, array<int, 3>)."""
    marked = set()
    for k, (_, t, _) in enumerate(toks):
        if t != "<" or toks[k - 1][0] != "ident":
            continue
        depth = 1
        for j in range(k + 1, len(toks)):
            kind, t2, _ = toks[j]
            if kind not in ("ident", "number") and t2 not in ("<", ">", ">>", "::", ",", "*", "&"):
                break
            depth += (t2 == "<") - {">": 1, ">>": 2}.get(t2, 0)
            if depth <= 0:
                marked.update(range(k, j + 1))
                break
    return marked


SWAP = {"+": "-", "-": "+", "*": "/", "/": "*", "+=": "-=", "-=": "+=", "*=": "/=", "/=": "*=",
        "<": "<=", "<=": "<", ">": ">=", ">=": ">", "==": "!=", "!=": "==", "&&": "||", "||": "&&",
        "true": "false", "false": "true", "break": "continue", "continue": "break",
        "min": "max", "max": "min", "fmin": "fmax", "fmax": "fmin"}
# a token after which + - * are binary operators (an operand ends there)
OPERAND_END = {"ident", "number"}


def literal_change(text):
    """The changed literal: integers 0→1, 1→0, n→n+1; floats with an exponent: 10x; others +1."""
    m = NUMBER.fullmatch(text)
    body, mantissa, exponent, suffix = m.group(1), m.group(2), m.group(3), m.group(4)
    if body.lower().startswith("0x"):
        return None
    if mantissa and "." not in mantissa and not exponent and "f" not in suffix.lower():
        value = int(mantissa)
        return f"{1 if value == 0 else 0 if value == 1 else value + 1}{suffix}"
    if exponent:
        e = int(exponent[1:])
        return f"{mantissa}e{e + 1}{suffix}"
    value = float(mantissa) + 1.0
    return f"{value!r}{suffix}"


def mutants_of(path):
    """[(id, offset, old, new)] of one source file, in file order."""
    text = (ROOT / NATIVE / path).read_text()
    toks = tokens(text)
    templates = template_brackets(toks)
    # the types declared in the kernels, so that `Chain* c` is a pointer, not a product
    declared = r"\b(?:struct|class|using)\s+(\w+)|^}\s*(\w+);"      # (and typedef struct {...} X;)
    types = TYPES | {t for f in (ROOT / NATIVE).glob("*.?pp")
                     for pair in re.findall(declared, f.read_text(), re.M) for t in pair if t}
    out = []

    def add(k, op, new):
        offset = toks[k][2]
        line = text.count("\n", 0, offset) + 1
        col = offset - text.rfind("\n", 0, offset)
        out.append((f"{path}:{line}:{col}:{op}", offset, toks[k][1], new))

    # array sizes in declarations (double T[16], out[2][3], `double a[3], b[3]`) are not mutated:
    # a larger array changes nothing, and nothing else about them compiles
    bracket_decl, last_decl, parens = [], False, 0
    for k, (kind, t, _) in enumerate(toks):
        prev = toks[k - 1] if k else ("op", ";", 0)
        parens += (t == "(") - (t == ")")
        if t == "[":
            before = toks[k - 2] if k >= 2 else ("op", ";", 0)
            decl = prev[0] == "ident" and (before[0] == "ident" or before[1] in ("*", "&") or
                                           (before[1] == "," and parens == 0))
            bracket_decl.append(decl or (prev[1] == "]" and last_decl))
        elif t == "]" and bracket_decl:
            last_decl = bracket_decl.pop()
        if k in templates:
            continue
        binary = (prev[0] in OPERAND_END and prev[1] not in KEYWORDS) or prev[1] in (")", "]")
        if t in ("+", "-", "/") and binary:
            add(k, f"{t}>{SWAP[t]}", SWAP[t])
        elif t == "*" and binary and prev[1] not in types and toks[k + 1][1] not in (")", ",", "&", "const"):
            add(k, "*>/", "/")
        elif t == "-" and not binary:
            add(k, "drop-unary-minus", "")
        elif t == "!":
            add(k, "drop-not", "")
        elif kind == "op" and t in SWAP and t not in ("+", "-", "*", "/"):
            add(k, f"{t}>{SWAP[t]}", SWAP[t])
        elif kind == "ident" and t in SWAP and (t in ("true", "false", "break", "continue")
                                                 or prev[1] == "::" or t in ("fmin", "fmax")):
            add(k, f"{t}>{SWAP[t]}", SWAP[t])
        elif kind == "number" and not (bracket_decl and bracket_decl[-1]):
            new = literal_change(t)
            if new is not None:
                add(k, f"{t}>{new}", new)
    return out


def includes(path, seen=None):
    """The files a source file includes with #include "...", transitively, itself first."""
    seen = seen if seen is not None else []
    if path not in seen:
        seen.append(path)
        for name in re.findall(r'^\s*#\s*include\s+"([^"]+)"', (ROOT / NATIVE / path).read_text(), re.M):
            includes(name, seen)
    return seen


def extensions_of(path):
    """The extension modules (.cpp stems) whose translation unit contains `path`."""
    return [cpp.stem for cpp in sorted((ROOT / NATIVE).glob("*.cpp")) if path in includes(cpp.name)]


# ---- building and testing -------------------------------------------------------------------
def compile_flags():
    """setup.py's build: sysconfig's CFLAGS (-DNDEBUG -fwrapv -O3 ...) then its extra args."""
    numpy_include = subprocess.run([str(PYTHON), "-c", "import numpy; print(numpy.get_include())"],
                                   capture_output=True, text=True, check=True).stdout.strip()
    get = lambda key: subprocess.run([str(PYTHON), "-c", f"import sysconfig; print(sysconfig.{key})"],  # noqa: E731
                                     capture_output=True, text=True, check=True).stdout.strip()
    cflags = [f for f in get("get_config_var('CFLAGS')").split() if f != "-g"]   # -g: no code change
    python_include = get("get_paths()['include']")
    return (["g++", "-shared", "-fPIC", *cflags, "-std=c++17", "-O2", "-fno-math-errno",
             f"-I{python_include}", f"-I{numpy_include}"], get("get_config_var('EXT_SUFFIX')"))


def build(name, flags, suffix, into):
    cmd = ["nice", "-n", "19", *flags, str(SCRATCH / NATIVE / f"{name}.cpp"),
           "-o", str(into / f"{name}{suffix}")]
    return subprocess.run(cmd, capture_output=True, text=True).returncode == 0


def run_tests(name, timeout, only=()):
    tests = [test_file(t) for t in (only or TESTS[name]) if (SCRATCH / test_file(t)).exists()]
    cmd = ["nice", "-n", "19", str(PYTHON), "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
           "--rootdir=.", "-o", "addopts=", *tests]
    env = {"PATH": "/usr/bin:/bin", "PYTHONDONTWRITEBYTECODE": "1", "OMP_NUM_THREADS": "1",
           "OPENBLAS_NUM_THREADS": "1", "HOME": str(WORK)}
    try:
        out = subprocess.run(cmd, cwd=SCRATCH, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "killed", "timeout"
    lines = out.stdout.strip().splitlines()
    status = "survived" if out.returncode == 0 else "killed"
    return status, (lines[-1] if lines else f"exit {out.returncode}")


def prepare(flags, suffix):
    """A fresh scratch tree with the unmutated kernels built into it (and kept in orig/)."""
    shutil.rmtree(SCRATCH, ignore_errors=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "*.so")
    for name in ["arm_kinematics", "arm_dynamics", "arm_control", "test", "config"]:
        shutil.copytree(ROOT / name, SCRATCH / name, ignore=ignore)
    shutil.copy(ROOT / "pyproject.toml", SCRATCH / "pyproject.toml")
    orig = WORK / "orig"
    orig.mkdir(parents=True, exist_ok=True)
    for name in TESTS:
        if not build(name, flags, suffix, orig):
            sys.exit(f"the unmutated {name}.cpp does not compile")
        shutil.copy(orig / f"{name}{suffix}", SCRATCH / NATIVE / f"{name}{suffix}")
    check = ("import arm_kinematics._native.chain as c, arm_kinematics._native.analytic_ik as a; "
             "print(c.__file__); print(a.__file__)")
    where = subprocess.run([str(PYTHON), "-c", check], cwd=SCRATCH, capture_output=True, text=True).stdout
    print(f"[native] the scratch imports:\n{where}", end="", flush=True)
    assert where.count(str(SCRATCH / NATIVE)) == 2, "the tests would not run the scratch's kernels"
    baseline = {}
    for name in TESTS:
        start = time.monotonic()
        status, last = run_tests(name, timeout=1800)
        baseline[name] = time.monotonic() - start
        print(f"[native] unmutated {name}: {last} ({baseline[name]:.0f} s)", flush=True)
        if status != "survived":
            sys.exit("the unmutated tree fails its tests: fix that first")
    return baseline


def run_mutant(mutant, flags, suffix, baseline, only=()):
    mid, offset, old, new = mutant
    path = mid.split(":")[0]
    source = SCRATCH / NATIVE / path
    text = source.read_text()
    assert text[offset:offset + len(old)] == old, mid
    source.write_text(text[:offset] + new + text[offset + len(old):])
    try:
        names = extensions_of(path)
        tmp = WORK / "obj"
        tmp.mkdir(exist_ok=True)
        if not all(build(name, flags, suffix, tmp) for name in names):
            return "not compiled", ""
        results = []
        for name in names:
            shutil.copy(tmp / f"{name}{suffix}", SCRATCH / NATIVE / f"{name}{suffix}")
            results.append(run_tests(name, max(60.0, 5 * baseline[name]), only))
            if results[-1][0] == "killed":
                break
        return results[-1]
    finally:
        source.write_text(text)
        for name in TESTS:
            shutil.copy(WORK / "orig" / f"{name}{suffix}", SCRATCH / NATIVE / f"{name}{suffix}")


def diff_line(mid, offset, old, new):
    text = (ROOT / NATIVE / mid.split(":")[0]).read_text()
    start, end = text.rfind("\n", 0, offset) + 1, text.find("\n", offset)
    return text[start:end].strip(), (text[start:offset] + new + text[offset + len(old):end]).strip()


def wilson(k, n, z=1.96):
    if not n:
        return 0.0, 0.0
    p, d = k / n, 1 + z * z / n
    centre, half = (p + z * z / (2 * n)) / d, z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return centre - half, centre + half


def summarise(results, mutants):
    by_id = {m[0]: m for m in mutants}
    counts = defaultdict(Counter)
    for mid, r in results.items():
        counts[mid.split(":")[0]][r["status"]] += 1
    total = sum(counts.values(), Counter())
    print("file                         killed survived not-compiled  score")
    for path in sorted(counts):
        c = counts[path]
        n = c["killed"] + c["survived"]
        print(f"{path:28} {c['killed']:6} {c['survived']:8} {c['not compiled']:12}  "
              f"{100.0 * c['killed'] / max(1, n):5.1f}%")
    n = total["killed"] + total["survived"]
    lo, hi = wilson(total["killed"], n)
    print(f"total: {total['killed']} killed / {n} compiled = {100.0 * total['killed'] / max(1, n):.1f}% "
          f"(95% Wilson {100 * lo:.1f}-{100 * hi:.1f}%), {total['not compiled']} not compiled")
    closed = [m for m, r in results.items() if r.get("before") == "survived" and r["status"] == "killed"]
    if closed:      # a recheck of the survivors on newer tests killed these
        k0 = total["killed"] - len(closed)
        lo0, hi0 = wilson(k0, n)
        print(f"before the recheck: {k0} killed / {n} = {100.0 * k0 / n:.1f}% (95% Wilson "
              f"{100 * lo0:.1f}-{100 * hi0:.1f}%); killed by the recheck: {', '.join(sorted(closed))}")
    for mid in sorted(m for m, r in results.items() if r["status"] == "survived"):
        before, after = diff_line(*by_id[mid]) if mid in by_id else ("?", "?")
        print(f"  survived {mid}\n      - {before}\n      + {after}")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="./arm mutate arm_kinematics._native",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--sample", type=int, default=300, help="seeded sample of this many mutants")
    parser.add_argument("--all", action="store_true", help="every mutant, not a sample")
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--files", default="", help="only these sources (comma-separated names)")
    parser.add_argument("--resume", action="store_true", help="keep results.json, skip mutants it has")
    parser.add_argument("--recheck-survivors", action="store_true",
                        help="run the survivors of results.json again on the current tests")
    parser.add_argument("--tests", default="",
                        help="with --recheck-survivors: only these test files (comma-separated stems); "
                             "the survivors passed the whole selection already")
    parser.add_argument("--match", default="", help="with --recheck-survivors: ids containing this")
    parser.add_argument("--summary", action="store_true", help="only print the summary of results.json")
    parser.add_argument("--list", action="store_true", help="only print the chosen mutants")
    args = parser.parse_args(argv)
    files = [f for f in args.files.split(",") if f] or sorted(
        p.name for p in (ROOT / NATIVE).iterdir() if p.suffix in (".cpp", ".hpp"))
    mutants = [m for f in files for m in mutants_of(f)]
    # in the sample's own (random) order: a run stopped early is still a random sample
    chosen = mutants if args.all or args.sample >= len(mutants) else random.Random(args.seed).sample(
        mutants, args.sample)
    results_path = WORK / "results.json"
    results = json.loads(results_path.read_text()) if results_path.exists() and (
        args.resume or args.recheck_survivors or args.summary) else {}
    if args.list:
        for m in chosen:
            print(m[0], "|", " → ".join(diff_line(*m)))
        return 0
    if args.summary:
        summarise(results, mutants)
        return 0
    if args.recheck_survivors:
        chosen = [m for m in mutants
                  if results.get(m[0], {}).get("status") == "survived" and args.match in m[0]]
    todo = [m for m in chosen if args.recheck_survivors or m[0] not in results]
    print(f"[native] {len(mutants)} mutants in {len(files)} files; {len(chosen)} chosen (seed {args.seed}), "
          f"{len(todo)} to run", flush=True)
    WORK.mkdir(parents=True, exist_ok=True)
    flags, suffix = compile_flags()
    baseline = prepare(flags, suffix)
    start = time.monotonic()
    for k, m in enumerate(todo):
        t0 = time.monotonic()
        status, detail = run_mutant(m, flags, suffix, baseline, [t for t in args.tests.split(",") if t])
        was = results.get(m[0], {}).get("status")
        results[m[0]] = {"status": status, "detail": detail, "seconds": round(time.monotonic() - t0, 1)}
        if was:
            results[m[0]]["before"] = was
        results_path.write_text(json.dumps(results, indent=1))      # an interrupted run keeps its results
        print(f"[native] {k + 1}/{len(todo)} {m[0]}: {status} ({detail}) "
              f"[{time.monotonic() - start:.0f} s]", flush=True)
    summarise(results, mutants)
    return 0


if __name__ == "__main__":
    sys.exit(main())
