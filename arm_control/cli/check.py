"""Validate a robot file (YAML or URDF) with the suite's own loader; no node needed.

Prints what the nodes would load: name, DH convention, frames, joints with their limits, and
whether the dynamics nodes can use it (every link's inertial data). A bad file exits 1 with
the loader's message, which names the file, the key and the problem.
"""
import inspect

from arm_control.cli.common import USAGE, CliError, Result

EXAMPLES = """\
  arm-suite check config/robots/puma560.yaml
  arm-suite check robot.urdf --base base_link --tip tool0 --json
  arm-suite check my_robot.yaml --strict"""


def add_arguments(parser):
    parser.add_argument("file", help="robot YAML (docs/design.md) or URDF file")
    parser.add_argument("--base", default="", metavar="LINK", help="base link of a URDF chain")
    parser.add_argument("--tip", default="", metavar="LINK", help="tip link of a URDF chain")
    parser.add_argument("--strict", action="store_true",
                        help="also reject what the loader only warns about (when it has a strict mode)")


def loader_options(load_robot, strict):
    """Keyword options of this version's load_robot; --strict only where it has `strict`."""
    if not strict:
        return {}
    if "strict" not in inspect.signature(load_robot).parameters:
        raise CliError("--strict: this version's robot loader has no strict mode", USAGE)
    return {"strict": True}


def run(args):
    from arm_kinematics.robot_description import RobotDescriptionError
    from arm_kinematics.robot_files import load_robot

    try:
        model = load_robot(args.file, "", args.base, args.tip, **loader_options(load_robot, args.strict))
    except (RobotDescriptionError, ValueError, OSError) as e:
        raise CliError(f"invalid robot file: {e}") from None
    data, lines = describe(model, args.file)
    return Result(data, "\n".join(lines))


def describe(model, label):
    """(JSON data, text lines) of what a node would load: frames, joints, limits, dynamics."""
    no_inertial = [j.name for j in model.joints if j.inertial is None]
    joints = []
    for k, j in enumerate(model.joints):
        unit = "rad" if j.type == "revolute" else "m"
        joints.append({"name": j.name, "type": j.type, "unit": unit,
                       "lower": float(model.lower[k]), "upper": float(model.upper[k]),
                       "velocity": float(model.velocity_limits[k]),
                       "acceleration": float(model.acceleration_limits[k]),
                       "jerk": float(model.jerk_limits[k]),
                       "effort": float(model.effort_limits[k]), "inertial": j.inertial is not None})
    data = {"file": label, "name": model.name, "dh_convention": model.dh_convention,
            "joints": joints, "base_frame": model.base_frame, "tool_frame": model.tool_frame,
            "frames": list(model.frame_names), "dynamics_ready": not no_inertial,
            "gravity": [float(g) for g in model.gravity_S]}
    w = max(len(j["name"]) for j in joints) + 2
    lines = [f"{label}: valid — {model.name}, {model.n} joints, {model.dh_convention} "
             f"convention, base {model.base_frame} -> tool {model.tool_frame}",
             f"  {'joint':<{w}}{'type':<10}{'lower':>9}{'upper':>9}{'vel':>8}{'acc':>8}{'effort':>9}"]
    for j in joints:
        lines.append(f"  {j['name']:<{w}}{j['type']:<10}{j['lower']:>9.4g}{j['upper']:>9.4g}"
                     f"{j['velocity']:>8.3g}{j['acceleration']:>8.3g}{j['effort']:>9.4g}")
    lines.append("  frames: " + ", ".join(model.frame_names))
    lines.append("  dynamics: ready (every link has inertial data)" if not no_inertial else
                 f"  dynamics: not available, no inertial data for {', '.join(no_inertial)}")
    return data, lines
