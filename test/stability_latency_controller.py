"""arm_controller with the state's latency passed to the control law (MeasuredState.latency =
clock now − stamp, when that is in [0, 1) s: the same clock, i.e. realtime; else 0). The nodes
are unchanged: this wraps ControlLoop.cycle to show the change proposed for the loop's owner
(stability_measure.py --latency runs it)."""
import time

import arm_control.control_loop as control_loop
from arm_control.controllers import MeasuredState

AGE = [0.0]


class LatentState(MeasuredState):
    def __init__(self, q, qd, wrench_T=None):
        super().__init__(q, qd, wrench_T, latency=AGE[0])


_cycle = control_loop.ControlLoop.cycle


def cycle(self, t, *args, **kwargs):
    age = time.time() - t
    AGE[0] = age if 0.0 <= age < 1.0 else 0.0
    return _cycle(self, t, *args, **kwargs)


control_loop.MeasuredState = LatentState
control_loop.ControlLoop.cycle = cycle

if __name__ == "__main__":
    from arm_control.nodes.arm_controller import main
    main()
