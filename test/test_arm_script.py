"""The ./arm entry point: idempotent set-up, and clear messages for missing prerequisites."""
import os
import pathlib
import subprocess
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
ARM = str(ROOT / "arm")


def path_without(tmp_path, *missing):
    """A PATH holding every tool of the real PATH except `missing` (symlinks in tmp_path)."""
    shadow = tmp_path / "bin"
    shadow.mkdir()
    for directory in os.environ["PATH"].split(os.pathsep):
        if not os.path.isdir(directory):
            continue
        for name in os.listdir(directory):
            if name in missing or (shadow / name).exists():
                continue
            (shadow / name).symlink_to(os.path.join(directory, name))
    return str(shadow)


def run_arm(*args, path=None):
    env = dict(os.environ)
    if path is not None:
        env["PATH"] = path
    return subprocess.run([ARM, *args], capture_output=True, text=True, env=env, timeout=600)


def test_second_setup_with_nothing_changed_is_quick():
    run_arm("setup")
    start = time.monotonic()
    result = run_arm("setup")
    assert result.returncode == 0, result.stderr
    assert time.monotonic() - start < 10.0
    assert "installing" not in result.stderr, "nothing changed, so nothing is reinstalled"


def test_missing_cmake_is_named_with_what_to_install(tmp_path):
    result = run_arm("setup", path=path_without(tmp_path, "cmake"))
    assert result.returncode == 1
    assert "cmake (apt-get install cmake)" in result.stderr


def test_missing_compilers_are_named(tmp_path):
    result = run_arm("setup", path=path_without(tmp_path, "c++", "g++", "cc", "gcc"))
    assert result.returncode == 1
    assert "C++ compiler" in result.stderr and "C compiler" in result.stderr


def test_unknown_command_fails_with_the_list_of_commands():
    result = run_arm("fly")
    assert result.returncode != 0
    assert "setup, demo, test, bench" in result.stderr


def test_env_twice_adds_each_path_entry_once():
    script = f'eval "$({ARM} env)"; eval "$({ARM} env)"; printf "%s\\n%s\\n" "$PATH" "$AMENT_PREFIX_PATH"'
    env = dict(os.environ, PATH="/usr/bin:/bin", AMENT_PREFIX_PATH="/opt/other")
    result = subprocess.run(["bash", "-c", script], capture_output=True, text=True, env=env, timeout=60)
    assert result.returncode == 0, result.stderr
    path, ament = result.stdout.splitlines()
    venv = str(ROOT / ".venv")
    assert path.split(":") == [venv + "/bin", "/usr/bin", "/bin"]
    assert ament.split(":") == [venv, "/opt/other"]
