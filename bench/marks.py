"""What every benchmark prints besides its figures: the machine, and each figure against its target."""
import os
import platform


def mark(value, target, unit, higher=False):
    """'[target <= 2 x: met]' or '[target <= 2 x: MISSED]' (higher: the target is a minimum)."""
    met = value >= target if higher else value <= target
    return f"[target {'>=' if higher else '<='} {target:g} {unit}: {'met' if met else 'MISSED'}]"


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_line():
    """One line naming the machine: CPU model, cores, load, Python, numpy and Pinocchio versions."""
    import numpy
    try:
        import pinocchio
        pin_version = pinocchio.__version__
    except ImportError:              # pragma: no cover - pinocchio is a runtime dependency
        pin_version = "absent"
    load = ", load %.1f" % os.getloadavg()[0] if hasattr(os, "getloadavg") else ""
    return (f"machine: {cpu_model()}, {os.cpu_count()} cores{load}; {platform.system()} "
            f"{platform.machine()}; {platform.python_implementation()} {platform.python_version()}; "
            f"numpy {numpy.__version__}, pinocchio {pin_version}")
