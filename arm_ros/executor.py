"""The executor every arm_suite node spins on, and the loop that spins it.

``rclpy.experimental.EventsExecutor`` is 2-3x the default SingleThreadedExecutor on these machines
(docs/bench.md), but in rclpy 7.1.6 its ``spin()`` never fires timers and ignores SIGINT and
SIGTERM; ``spin_once`` in a loop works with both executors, so both are driven that way. The
environment variable ARM_EXECUTOR picks one for every node of a run (bringup's children inherit
it): ``events`` (the default) or ``single`` (rclpy's default executor, the fallback; also taken
when this rclpy has no EventsExecutor).

rclpy 7.1.6's EventsExecutor cannot deliver a MessageInfo: a subscription callback taking one
(``callback(msg, info)``, as bag_recorder's) fails there with "SystemError: null argument to
internal routine" on every message. spin() looks at the node's subscriptions whenever their
number changes (the recorder subscribes as topics appear) and moves a node with such a callback
to the default executor before its first message, with a warning naming the callback.

Once a node runs, an exception escaping one of its callbacks (its own, or rclpy's parameter
services given a value rclpy cannot convert) is logged with the callback's name and the node
keeps serving: one bad request must not take the node, and with it the suite, down.
"""
import os
import time

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.subscription import Subscription

EXECUTOR_VARIABLE = "ARM_EXECUTOR"
EXECUTORS = ("events", "single")
# spin_once's timeout. Both executors wake at once on shutdown (rclpy's signal handler shuts the
# context down and wakes them); this only bounds how late a shutdown from elsewhere is seen.
SPIN_TIMEOUT = 0.1      # s
# A callback that fails on every message (1 kHz) must not flood the log: the first failure of
# each callback is logged, then at most one line per this period with the count in between.
FAILURE_LOG_PERIOD = 5.0  # s
# rclpy's signal handler shuts the context down from its own thread: a take racing it can raise
# (RCLError) before ok() turns False; that long is waited before it counts as a callback's error.
SHUTDOWN_RACE = 0.2     # s


def executor_kind(environ=None):
    """'events' or 'single' from ARM_EXECUTOR (unset or empty: events); ValueError otherwise."""
    value = (os.environ if environ is None else environ).get(EXECUTOR_VARIABLE, "").strip().lower()
    if not value:
        return "events"
    if value not in EXECUTORS:
        raise ValueError(f"{EXECUTOR_VARIABLE}={value!r}: must be one of {', '.join(EXECUTORS)}")
    return value


def make_executor(context=None, kind=None):
    """(executor, kind): the executor ARM_EXECUTOR asks for, the default one if rclpy lacks it."""
    kind = kind or executor_kind()
    if kind == "events":
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            kind = "single"
        else:
            return EventsExecutor(context=context), kind
    return SingleThreadedExecutor(context=context), kind


# Frames of the executors themselves: the callback is the first frame of a traceback outside them.
_EXECUTOR_FILES = tuple(os.path.join(os.path.dirname(rclpy.__file__), name)
                        for name in ("executors.py", "task.py", "experimental")) + (__file__,)


def callback_name(error):
    """(qualified name of the callback the error escaped from, 'file:line' where it was raised)."""
    name, where, tb = "?", "?", error.__traceback__
    while tb is not None:
        code = tb.tb_frame.f_code
        if name == "?" and not code.co_filename.startswith(_EXECUTOR_FILES):
            name = getattr(code, "co_qualname", code.co_name)
        where = f"{code.co_filename}:{tb.tb_lineno}"
        tb = tb.tb_next
    return name, where


class CallbackFailures:
    """Logs the exceptions escaping a node's callbacks, throttled per callback."""

    def __init__(self, logger, clock=time.monotonic):
        self.logger, self.clock = logger, clock
        self.seen = {}      # callback name -> [time of the last line, failures since]

    def log(self, error):
        name, where = callback_name(error)
        now = self.clock()
        entry = self.seen.get(name)
        if entry is not None and now - entry[0] < FAILURE_LOG_PERIOD:
            entry[1] += 1
            return
        since = f" ({entry[1]} more failures since the last report)" if entry and entry[1] else ""
        self.seen[name] = [now, 0]
        self.logger.error(f"callback {name} raised {type(error).__name__}: {error} (at {where}){since}; "
                          "the node keeps running")


def message_info_callback(node):
    """The name of a subscription callback of `node` that takes a MessageInfo, or None."""
    for subscription in node.subscriptions:
        # rclpy's own reading of the callback's signature (Subscription.__init__, rclpy 7.1.6)
        if getattr(subscription, "_callback_type", None) == Subscription.CallbackType.WithMessageInfo:
            return getattr(subscription.callback, "__qualname__", repr(subscription.callback))
    return None


def default_executor_for(node, executor):
    """`node` moved from `executor` to a new SingleThreadedExecutor (see the module's doc)."""
    executor.remove_node(node)
    executor.shutdown()
    single = SingleThreadedExecutor(context=node.context)
    single.add_node(node)
    return single


def spin(node, executor, kind="events", stopped=lambda: False):
    """Run `executor` (holding `node`) until stopped() (a Ctrl-C or SIGTERM seen by the caller's
    handler) or the node's context shuts down (rclpy.try_shutdown). An exception escaping a
    callback is logged, never fatal."""
    context = node.context
    failures = CallbackFailures(node.get_logger())
    subscriptions = -1      # checked for MessageInfo callbacks while on the EventsExecutor
    while context.ok() and not stopped():
        if kind == "events" and len(node._subscriptions) != subscriptions:
            subscriptions = len(node._subscriptions)
            culprit = message_info_callback(node)
            if culprit is not None:
                node.get_logger().warn(f"{culprit} takes a MessageInfo, which the EventsExecutor of "
                                       "rclpy 7.1.6 cannot deliver: running on the default executor")
                executor, kind = default_executor_for(node, executor), "single"
        try:
            executor.spin_once(timeout_sec=SPIN_TIMEOUT)
        except ExternalShutdownException:
            break
        except Exception as e:    # a callback's error: logged with its name
            if isinstance(e, RuntimeError):
                deadline = time.monotonic() + SHUTDOWN_RACE
                while context.ok() and time.monotonic() < deadline:
                    time.sleep(0.01)
            if not context.ok():
                break
            failures.log(e)
