"""main() of every arm_suite node: --help, start-up, the executor loop, shutdown and exit codes.

Exit codes: 0 after a run ended by Ctrl-C, SIGTERM or the node itself; 2 "cannot start" when the
node's construction fails (bad robot file, bad parameter: a ValueError); 128 + the signal's number
when SIGINT or SIGTERM arrives before the node runs (one line says so: a caller, e.g. bringup
or a recording, must not take a node that never ran for one that stopped cleanly). Once the node
runs, an exception in a callback is logged and the node keeps serving (nodes/executor.py).
"""
import gc
import os
import signal
import sys

from arm_ros.executor import make_executor, spin

RCLPY_OWN_PARAMETERS = {"use_sim_time", "start_type_description_service"}   # every rclpy node has them
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def wants_help(argv):
    """True when -h/--help comes before --ros-args (after it, the words belong to ROS)."""
    words = argv[1:]
    if "--ros-args" in words:
        words = words[:words.index("--ros-args")]
    return "-h" in words or "--help" in words


def print_node_help(node_class, parameters, executable):
    """Usage, what the node does (its module docstring) and every parameter of its table."""
    doc = (sys.modules[node_class.__module__].__doc__ or "").strip()
    print(f"usage: {executable} [-h] [--ros-args -p NAME:=VALUE ... | --params-file FILE]\n")
    if doc:
        print(doc + "\n")
    print("parameters (set with --ros-args -p NAME:=VALUE):")
    for p in parameters:
        print(p.help_text())


def print_help(node_class, parameters, argv):
    executable = os.path.basename(argv[0]) if argv else node_class.__name__
    try:
        if parameters is None:
            print(f"usage: {executable} [--ros-args ...]\n(no parameter table: this node does not "
                  "list its parameters; see arm_ros/common.py, Parameter)")
        else:
            print_node_help(node_class, parameters, executable)
        sys.stdout.flush()
    except BrokenPipeError:
        # `--help | head` closed the pipe: what the reader wanted is printed; Python would flush
        # again at exit and print a traceback, so stdout goes to /dev/null first.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def check_declared(node, parameters):
    """The node declared exactly its table (plus rclpy's own): a parameter added with a bare
    declare() would be missing from --help."""
    declared = set(node.list_parameters([], 0).names) - RCLPY_OWN_PARAMETERS
    listed = {p.name for p in parameters}
    if declared != listed:
        raise ValueError(
            "the parameter table and the declarations differ: declared but not in the table: "
            f"{sorted(declared - listed)}, in the table but not declared: {sorted(listed - declared)}")


def settle_garbage_collector():
    """After start-up: collect once, then move every object alive (the modules, the robot model,
    the node) into the collector's permanent generation (gc.freeze). Python's oldest-generation
    collection walks every tracked object; with rclpy, numpy and Pinocchio loaded that is a pause
    of milliseconds every few seconds in a 1 kHz loop, spent on objects that live as long as the
    process. Frozen, they are not walked again; what the node allocates later is collected as
    before."""
    gc.collect()
    gc.freeze()


class StartupInterrupted(BaseException):
    """SIGINT or SIGTERM before the node ran (a BaseException, as KeyboardInterrupt is)."""


class StopSignals:
    """Remembers the first SIGINT/SIGTERM; while `starting`, a signal aborts the start-up.

    The node's only signal handler (rclpy.init without its own): Python runs it in the main
    thread between two spin_once calls or between a callback's lines, and the spin loop ends on
    it. rclpy's handler instead shut the context down from its own thread while a callback ran,
    which then failed ("publisher's context is invalid", logged FATAL by the EventsExecutor, now
    and then an unclean exit)."""

    def __init__(self):
        self.received = None
        self.starting = True
        self.installed = True
        for signum in STOP_SIGNALS:
            try:
                signal.signal(signum, self.on_signal)
            except ValueError:      # not the main thread (a test calling run_node): rclpy's only
                self.installed = False

    def on_signal(self, signum, frame):
        if self.received is None:
            self.received = signum
        if self.starting:
            raise StartupInterrupted(signum)

    def interrupted_startup(self, node_class):
        """SystemExit(128 + signal) and one line saying why."""
        signum = self.received or signal.SIGINT
        print(f"[{node_class.__name__}] stopped by {signal.Signals(signum).name} during start-up: "
              "the node did not run", flush=True)
        return SystemExit(128 + signum)


def own_handler_only(stop):
    """rclpy's SignalHandlerOptions: none of rclpy's where StopSignals handles both signals (the
    main thread), else rclpy's own (a node run from another thread, e.g. by a test)."""
    from rclpy.signals import SignalHandlerOptions
    return SignalHandlerOptions.NO if stop.installed else SignalHandlerOptions.ALL


def start(node_class, parameters, stop):
    """The node and its executor; the start-up's errors become the exits of run_node."""
    try:
        node = node_class()
        # Built (it has said it runs): a signal from now on is a stop, which the spin loop sees
        # at once, not an interrupted start-up (the executor and the collection below take a
        # while under load: a SIGINT right after the node's first lines exited 130).
        stop.starting = False
        if parameters is not None:
            check_declared(node, parameters)
        executor, kind = make_executor(context=node.context)
        executor.add_node(node)
        settle_garbage_collector()
        return node, executor, kind
    except (StartupInterrupted, KeyboardInterrupt):
        raise stop.interrupted_startup(node_class) from None
    except Exception as e:
        if stop.received is not None:   # whatever the signal's shutdown made construction raise
            raise stop.interrupted_startup(node_class) from None
        if isinstance(e, ValueError):   # RobotDescriptionError, JointStateError, bad parameters
            print(f"[{node_class.__name__}] cannot start: {e}", flush=True)
            raise SystemExit(2) from None
        raise


def run_node(node_class, args=None, parameters=None):
    """main() of every node: --help, init, spin, and a clean shutdown on Ctrl-C or SIGTERM.

    parameters: the node's table of Parameter; `--help` prints it and exits 0 before
    rclpy.init (no node starts), and at start-up the declared parameters must match it.
    """
    argv = sys.argv if args is None else list(args)
    if wants_help(argv):
        print_help(node_class, parameters, argv)
        raise SystemExit(0)
    import rclpy

    stop = StopSignals()
    node = None
    try:
        try:
            rclpy.init(args=args, signal_handler_options=own_handler_only(stop))
            node, executor, kind = start(node_class, parameters, stop)
        except StartupInterrupted:      # between StopSignals and start()
            raise stop.interrupted_startup(node_class) from None
        spin(node, executor, kind, stopped=lambda: stop.received is not None)
    finally:
        stop.starting = False
        if node is not None:
            node.destroy_node()
        try:
            rclpy.try_shutdown()
        except RuntimeError:   # the SIGINT handler shut the context down between check and call
            pass
