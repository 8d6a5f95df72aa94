"""Where the recorder may write: the bag directory it was given, and nowhere else.

The rule (what `ros2 bag record -o` does, made strict enough that a launch-time parameter
cannot be turned into a write elsewhere):
- `output` names a new directory: nothing may exist under that name (a directory, a file, or a
  symlink, even a dangling one); an existing bag is never overwritten.
- No `..` component: the bag goes exactly where the path says, not beside it.
- With `output_root` (a directory that exists), `output` is taken relative to it (an absolute
  `output` must lie under it), and the path with every symlink resolved must still lie under
  the root's resolved path: a symlink inside the root that points out of it is refused.
- Without `output_root`, a relative `output` is relative to the working directory, an absolute
  one is taken as given (the user who starts the recorder names the place, as with rosbag2).
Each refusal is a ValueError naming the parameter. Pure: no ROS.
"""
import os
import time


def default_bag_name(now=None):
    """rosbag2's default: bag_<UTC date-time>."""
    return time.strftime("bag_%Y_%m_%d-%H_%M_%S", time.gmtime(now))


def bag_output_path(output, output_root="", cwd=None):
    """The absolute, symlink-free path of the bag directory to create; ValueError naming
    'output' or 'output_root' when the rule above refuses it."""
    cwd = os.getcwd() if cwd is None else cwd
    root = None
    if output_root:
        root = os.path.join(cwd, output_root)
        if not os.path.isdir(root):
            raise ValueError(f"parameter 'output_root': {output_root!r} is not an existing directory")
        root = os.path.realpath(root)
    output = output or default_bag_name()
    if ".." in output.replace("\\", "/").split("/"):
        raise ValueError(f"parameter 'output': {output!r} contains '..'; name the bag directory "
                         "itself")
    path = os.path.normpath(os.path.join(root or cwd, output))
    if os.path.lexists(path):
        kind = "a symlink" if os.path.islink(path) else "a directory" if os.path.isdir(path) else "a file"
        raise ValueError(f"parameter 'output': {path} already exists ({kind}): nothing was "
                         "overwritten; choose another name")
    resolved = os.path.realpath(path)
    if root is not None and os.path.commonpath([root, resolved]) != root:
        via = "" if resolved == path else f" (through a symlink it is {resolved})"
        raise ValueError(f"parameter 'output': {path} is outside output_root {root}{via}")
    return resolved
