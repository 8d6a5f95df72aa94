# shellcheck shell=bash
# The steps of `./arm setup` (sourced by ./arm, which defines ROOT, VENV, say, die,
# system_has_package and UPSTREAM_INTERFACES).
#
#   venv -> wheels -> patch -> tf2_msgs | control_msgs | arm_interfaces | arm_suite (side by side)
#
# Each step is redone only when its own inputs change: $STAMPS/<step> holds the hash of the
# inputs it last succeeded with, and a failed step writes none. A new pin in requirements.txt
# reinstalls the wheels but rebuilds no interface package, unless it is a ROS or numpy pin (what
# the generated code is built against); an edited .msg rebuilds only its package. The end of a
# set-up that did something prints each step's wall time.
STAMPS="$VENV/.arm_stamps"
SETUP_LOGS="$ROOT/build"
# How the interface packages are built: only what rclpy uses (tools/rosidl_python_only.cmake),
# unless ARM_INTERFACES_CPP=1 asks for the C++ type supports too.
INTERFACES_CMAKE_ARGS=(-DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release)
[ -n "${ARM_INTERFACES_CPP:-}" ] \
    || INTERFACES_CMAKE_ARGS+=(-DCMAKE_PROJECT_INCLUDE="$ROOT/tools/rosidl_python_only.cmake")

# hash_of FILE...: one hash of the files named relative to ROOT (path and content) and of stdin.
hash_of() {
    { cat; (cd "$ROOT" && for f in "$@"; do [ -f "$f" ] && { echo "$f"; cat "$f"; }; done; true); } \
        | sha256sum | cut -d' ' -f1
}
step_is_current() { [ "$2" = "$(cat "$STAMPS/$1" 2>/dev/null || true)" ]; }
step_done() { mkdir -p "$STAMPS"; echo "$2" >"$STAMPS/$1"; }

# Each step's inputs (besides the interpreter, part of every one).
wheels_inputs() { echo "$PYTHON_VERSION" | hash_of requirements.txt; }
patch_inputs() { wheels_inputs | hash_of tools/patch_ros_cmake_exports.py; }
# interface_inputs NAME SRC: the package's files, where it comes from, and what it is built with.
interface_inputs() {
    local files=()
    mapfile -t files < <(cd "$ROOT" && find "${2#"$ROOT"/}" -path '*/upstream' -prune -o -type f \( -name CMakeLists.txt \
        -o -name package.xml -o -name '*.msg' -o -name '*.srv' -o -name '*.action' \) -print | LC_ALL=C sort)
    { echo "$PYTHON_VERSION"; grep -E '^(ros-jazzy-|numpy)' "$ROOT/requirements.txt"
      printf '%s\n' "${INTERFACES_CMAKE_ARGS[@]}"; system_has_package "$1" || echo "built here"; } \
        | hash_of "${files[@]}" tools/rosidl_python_only.cmake tools/patch_ros_cmake_exports.py
}
# The editable install: setup.py's metadata and the compiled kernels it builds in place.
suite_inputs() {
    local kernels=()
    mapfile -t kernels < <(cd "$ROOT" && ls arm_kinematics/_native/*.cpp arm_kinematics/_native/*.hpp 2>/dev/null)
    echo "$PYTHON_VERSION" | hash_of setup.py setup.cfg package.xml resource/arm_suite "${kernels[@]}"
}

# The module each step provides: a step whose module is not there is redone. (Found, not
# imported: importing rclpy and numpy would be most of a set-up that has nothing to do.)
declare -A STEP_MODULE=([wheels]=rclpy [tf2_msgs]=tf2_msgs.msg [control_msgs]=control_msgs.action
                        [arm_interfaces]=arm_interfaces.srv [arm_suite]=arm_kinematics)
# Prints the steps whose module is missing (every step when the venv's python cannot run).
steps_missing_modules() {
    local steps=("${!STEP_MODULE[@]}") modules=() step
    for step in "${steps[@]}"; do modules+=("${STEP_MODULE[$step]}"); done
    "$VENV/bin/python" -c '
import importlib.util, sys
names = sys.argv[1:]
for step, module in zip(names[:len(names) // 2], names[len(names) // 2:]):
    try:
        found = importlib.util.find_spec(module) is not None
    except Exception:
        found = False
    if not found:
        print(step)' "${steps[@]}" "${modules[@]}" 2>/dev/null || printf '%s\n' "${steps[@]}"
}

# ---- wall and CPU time per step ------------------------------------------------------------
now() { echo "${EPOCHREALTIME:-$(date +%s.%N)}"; }
seconds_since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
# children_cpu VAR: user+sys CPU seconds of the children this shell has waited for, from bash's
# `times` (run here, not in a $(...) subshell, whose counters start at zero).
children_cpu() {
    local file="$SETUP_TIMES/.times.$BASHPID"
    times >"$file"
    printf -v "$1" '%s' "$(awk 'NR == 2 { split($1, u, /[ms]/); split($2, s, /[ms]/)
        printf "%.1f", u[1] * 60 + u[2] + s[1] * 60 + s[2] }' "$file")"
}
# timed STEP COMMAND...: runs COMMAND, then notes its wall and CPU time (in a background job too).
timed() {
    local step="$1" start cpu_before cpu_after; shift
    start="$(now)"; children_cpu cpu_before
    "$@" || return
    children_cpu cpu_after
    awk -v w="$(seconds_since "$start")" -v a="$cpu_before" -v b="$cpu_after" \
        'BEGIN { printf "%.1f s (CPU %.1f s)", w, b - a }' >"$SETUP_TIMES/$step"
}
STEP_ORDER=(venv wheels patch tf2_msgs control_msgs arm_interfaces arm_suite)
print_step_times() {
    local line="" step cpu
    for step in "${STEP_ORDER[@]}"; do
        [ -f "$SETUP_TIMES/$step" ] && line="${line:+$line, }$step $(cat "$SETUP_TIMES/$step")"
    done
    children_cpu cpu
    [ -z "$line" ] || say "set-up: $line"
    say "set-up: $(seconds_since "$SETUP_START") s wall, CPU (user+sys) ${cpu} s${SIDE_BY_SIDE:+ ($SIDE_BY_SIDE side by side)}"
}

# ---- the steps ------------------------------------------------------------------------------
install_wheels() {
    say "installing pinned dependencies (requirements.txt)"
    # --no-compile: bytecode is then written on first import, only for the modules used.
    "$VENV/bin/python" -m pip install --disable-pip-version-check -q --no-compile -r "$ROOT/requirements.txt" \
        2> >(grep -v "is ignored: it is neither a file nor a directory" >&2) || die "installing requirements.txt failed"
}
patch_exports() {
    say "repairing the ROS wheels' CMake include paths for this interpreter"
    "$VENV/bin/python" "$ROOT/tools/patch_ros_cmake_exports.py" "$VENV" >/dev/null
}
# pip's editable install of arm_suite: the console scripts, and the compiled kernels built in place.
install_suite_editable() {
    say "installing arm_suite (editable) with its node executables and compiled kernels"
    "$VENV/bin/python" -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e "$ROOT" \
        >"$SETUP_LOGS/arm_suite.log" 2>&1 || { tail -40 "$SETUP_LOGS/arm_suite.log" >&2
        die "installing arm_suite failed (building its compiled kernels needs a C++17 compiler and python3-dev; log: $SETUP_LOGS/arm_suite.log)"; }
}

# Removes from the venv what the last build of interface package $1 installed, so a dropped
# definition does not linger, and the folders that leaves empty (but for bytecode), which would
# still import as namespace packages; deepest first, so a parent empties after its children.
uninstall_interfaces() {
    local manifest="$SETUP_LOGS/$1/install_manifest.txt" dir
    [ -f "$manifest" ] || return 0
    grep "^$VENV/" "$manifest" | xargs -r -d '\n' rm -f
    grep "^$VENV/" "$manifest" | xargs -r -d '\n' -n1 dirname | sort -u -r | while read -r dir; do
        rm -rf "$dir/__pycache__"; rmdir "$dir" 2>/dev/null || true
    done
}

# Generates and installs the rosidl interface package $1 from source folder $2 into the venv.
# build/$1 is kept with the key it was built for: a venv made anew with the same inputs (same
# path, interpreter and pins) only installs it again.
build_interfaces() {
    local name="$1" src="$2" key="$3" build="$SETUP_LOGS/$1" log="$SETUP_LOGS/$1.log"
    uninstall_interfaces "$name"
    if [ "$key" = "$(cat "$build.key" 2>/dev/null || true)" ] && [ -f "$build/install_manifest.txt" ]; then
        say "installing $name (built before with the same inputs: $build)"
        cmake --install "$build" >>"$log" 2>&1 || die "installing $name failed (log: $log)"
        return 0
    fi
    say "building $name"
    rm -rf "$build" "$build.key"
    cmake -S "$src" -B "$build" -DCMAKE_INSTALL_PREFIX="$VENV" -DPython3_EXECUTABLE="$VENV/bin/python" \
        "${INTERFACES_CMAKE_ARGS[@]}" >"$log" 2>&1 \
        || { tail -40 "$log" >&2; die "configuring $name failed (log: $log)"; }
    cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" >>"$log" 2>&1 \
        || { tail -40 "$log" >&2; die "building $name failed (log: $log)"; }
    cmake --install "$build" >>"$log" 2>&1 || die "installing $name failed (log: $log)"
    echo "$key" >"$build.key"
}

# interface_step NAME SRC KEY: package NAME from the ROS install when it has one, else built here.
interface_step() {
    local name="$1" src="$2" key="$3" prefix
    if prefix="$(system_has_package "$name")"; then
        say "using $name of the ROS install ($prefix)"
        uninstall_interfaces "$name"       # an earlier copy of ours would hide the system's
    else
        timed "$name" build_interfaces "$name" "$src" "$key"
    fi
    step_done "$name" "$key"
}

setup_steps() {
    SETUP_START="$(now)"
    SETUP_TIMES="$(mktemp -d)"
    trap 'rm -rf "$SETUP_TIMES"' EXIT
    mkdir -p "$SETUP_LOGS"
    rm -f "$VENV/.arm_setup_stamp" "$VENV/.arm_native_stamp"     # the one-stamp set-up of before
    if [ ! -x "$VENV/bin/python" ]; then
        say "creating .venv with $PYTHON ($("$PYTHON" -V 2>&1))"
        timed venv "$PYTHON" -m venv "$VENV" || die "could not create .venv: install python3-venv for $PYTHON"
    fi
    PYTHON_VERSION="$("$VENV/bin/python" -VV)"
    local broken key ran=0
    broken=" $(steps_missing_modules | tr '\n' ' ') "
    key="$(wheels_inputs)"
    if ! step_is_current wheels "$key" || [[ "$broken" == *" wheels "* ]]; then
        timed wheels install_wheels; step_done wheels "$key"; ran=1
    fi
    key="$(patch_inputs)"         # after any pip run: a reinstalled wheel brings its files unpatched
    if [ "$ran" = 1 ] || ! step_is_current patch "$key"; then
        timed patch patch_exports; step_done patch "$key"; ran=1
    fi

    # The interface packages do not depend on each other (nor on arm_suite): built side by side,
    # their single-threaded configure and generation steps overlap the others' compiling.
    local name src pid pids=() together=() failed=0
    for name in "${UPSTREAM_INTERFACES[@]}" arm_interfaces; do
        src="$ROOT/interfaces/upstream/$name"; [ "$name" != arm_interfaces ] || src="$ROOT/interfaces"
        key="$(interface_inputs "$name" "$src")"
        if ! step_is_current "$name" "$key" || [[ "$broken" == *" $name "* ]]; then
            interface_step "$name" "$src" "$key" & pids+=("$!"); together+=("$name")
        fi
    done
    key="$(suite_inputs)"
    if ! step_is_current arm_suite "$key" || [[ "$broken" == *" arm_suite "* ]]; then
        { timed arm_suite install_suite_editable; step_done arm_suite "$key"; } & pids+=("$!"); together+=(arm_suite)
    fi
    [ ${#together[@]} -lt 2 ] || SIDE_BY_SIDE="${together[*]}"
    for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
    [ "$failed" = 0 ] || die "set-up failed (logs: $SETUP_LOGS/*.log)"
    if [ "$ran" = 1 ] || [ ${#pids[@]} -gt 0 ]; then
        "$VENV/bin/python" -c 'import rclpy, arm_interfaces.srv, tf2_msgs.msg, control_msgs.action, arm_kinematics' \
            || die "set-up finished but the suite does not import"
        print_step_times
        say "set-up done"
    fi
    rm -rf "$SETUP_TIMES"; trap - EXIT
}
