"""Sanity of the /joint_states stamps the controller's loop is timed by (pure, no ROS).

The loop answers a state only if its stamp is after the last one answered. One state with a
far-future stamp (a bad publisher, a clock set wrong) would then silence it for good, as would a
lockstep driver restarting with its clock back at 0. So a stamp is also checked against the
wall clock between two states (a jump ahead by more than the wall clock went on, plus a margin,
is refused), and when only refused or stale states arrive for ``resync_after`` s of wall clock
the time base is taken to have changed: the caller ends what was running and starts again from
the stamps now coming in.
"""

OK, REFUSED, RESYNC = "ok", "refused", "resync"


class StampWatch:
    """check(t, wall) per state: OK (t is after the last good stamp and not too far ahead),
    REFUSED (stale or a jump; ``reason`` says which) or RESYNC (refused for resync_after s:
    accept t as the new time base). max_jump: the stamps may run this much further ahead than
    the wall clock between two states (a lockstep driver faster than real time steps by its
    period per state)."""

    def __init__(self, max_jump=1.0, resync_after=1.0):
        self.max_jump, self.resync_after = max_jump, resync_after
        self.last_t = self.last_wall = None
        self.refused_since = None      # wall time of the first refused state in a row
        self.refused = 0               # refused states in a row
        self.reason = ""

    def check(self, t, wall):
        last = self.last_t
        if last is None:
            return self._accept(t, wall, OK)
        if t <= last:
            self.reason = f"stale /joint_states: stamp {t:.6f} s not after {last:.6f} s"
        elif t - last > self.max_jump + (wall - self.last_wall):
            self.reason = (f"/joint_states stamp {t:.6f} s jumps {t - last:.6g} s ahead of the last "
                           f"({last:.6f} s) in {wall - self.last_wall:.3g} s of wall clock")
        else:
            return self._accept(t, wall, OK)
        if self.refused_since is None:
            self.refused_since = wall
        self.refused += 1
        if wall - self.refused_since >= self.resync_after:
            return self._accept(t, wall, RESYNC)
        return REFUSED

    def restart(self):
        """Forget the time base (the next stamp is taken as it comes)."""
        self.last_t = None

    def _accept(self, t, wall, verdict):
        self.last_t, self.last_wall = t, wall
        self.refused_since, self.refused = None, 0
        return verdict
