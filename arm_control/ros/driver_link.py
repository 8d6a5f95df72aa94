"""What arm_controller knows of the driver it commands, from the driver's latched ``~/status``.

sim_driver announces its command interface, time mode and lockstep period in the values of its
``~/status`` (transient local) and says there why its brakes are on. The controller reads it so
the two agree by themselves: with ``command_interface`` left at ``auto`` the controller takes
the driver's; set explicitly and different, goals are refused with a message naming both. A
driver that is not sim_driver (no such status) is commanded in the interface given.
"""
from diagnostic_msgs.msg import DiagnosticStatus

from arm_ros.common import LATCHED

AUTO = "auto"
# Modes whose law is an effort: on a position or velocity interface only the reference would
# reach the joints, so they are refused there (computed_torque and hold follow the reference).
EFFORT_MODES = ("joint_pd", "cartesian", "compliance", "force", "hybrid")


def effort_mode_refusal(mode, interface):
    """'' if `mode` can run on `interface`, else why not."""
    if mode in EFFORT_MODES and interface != "effort":
        return (f"mode {mode} needs the effort interface; the driver's command interface is "
                f"{interface} (modes on {interface}: hold, computed_torque)")
    return ""


class DriverLink:
    """interface: the command interface to send (None while ``auto`` waits for the driver's
    status); time_mode: the driver's ("" = unknown); brake: why the driver says its brakes are
    on ("" = they are not, or unknown). on_interface(interface) is called when it is learnt."""

    def __init__(self, node, requested_interface, topic, on_interface=lambda interface: None):
        self.requested, self.topic, self.on_interface = requested_interface, topic, on_interface
        self.interface = None if requested_interface == AUTO else requested_interface
        self.announced = ""           # the driver's interface as its status says ("" = not heard)
        self.time_mode = ""
        self.lockstep_period = 0.0
        self.brake = ""
        self.braked = False
        node.create_subscription(DiagnosticStatus, topic, self.on_status, LATCHED)

    @property
    def lockstep(self):
        return self.time_mode == "lockstep"

    def on_status(self, msg):
        values = {kv.key: kv.value for kv in msg.values}
        self.braked = values.get("braked") == "true"
        self.brake = values.get("brake", "") if self.braked else ""
        self.time_mode = values.get("time_mode", self.time_mode)
        try:
            self.lockstep_period = float(values.get("lockstep_period", self.lockstep_period))
        except ValueError:
            pass
        announced = values.get("command_interface", "")
        if announced and announced != self.announced:
            self.announced = announced
            if self.requested == AUTO:
                self.interface = announced
            self.on_interface(self.interface)

    def mismatch(self):
        """'' when the interface sent is the one the driver reads (or the driver does not say)."""
        if self.announced and self.interface != self.announced:
            return (f"command_interface: the controller sends {self.interface} commands but the "
                    f"driver ({self.topic}) reads {self.announced}; give both the same value, or leave "
                    f"the controller's at {AUTO}")
        return ""

    def problem(self, mode):
        """Why the controller cannot drive the joints in `mode` ('' = it can)."""
        if self.interface is None:
            return (f"command_interface {AUTO}: waiting for the driver to announce its interface on "
                    f"{self.topic}")
        return self.mismatch() or effort_mode_refusal(mode, self.interface)
