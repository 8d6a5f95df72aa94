"""Sampling a trajectory at a fixed period.

Every planner returns an object with ``duration`` (s) and ``evaluate(times) -> (positions,
velocities, accelerations)``, each (N, n); :func:`sample_trajectory` turns it into a
:class:`JointTrajectorySamples` record.
"""
import numpy as np

from arm_control.trajectory.records import JointTrajectorySamples, TrajectoryError


def sample_times(duration, period):
    """Times 0, period, 2·period, … and always ``duration`` itself as the last sample.

    A regular sample closer than 1e-9·period to the end is replaced by the end, so no two
    samples are (numerically) the same instant.

    >>> sample_times(0.25, 0.1)
    array([0.  , 0.1 , 0.2 , 0.25])
    >>> sample_times(0.3, 0.1)
    array([0. , 0.1, 0.2, 0.3])
    >>> sample_times(0.0, 0.1)
    array([0.])
    """
    duration = float(duration)
    period = float(period)
    if not np.isfinite(period) or period <= 0.0:
        raise ValueError(f"period must be a finite number > 0 s, got {period}")
    if not np.isfinite(duration) or duration < 0.0:
        raise ValueError(f"duration must be a finite number >= 0 s, got {duration}")
    count = int(np.floor(duration / period + 1e-9))
    times = np.arange(count + 1) * period
    times = times[times < duration - 1e-9 * period]
    return np.append(times, duration)


def sample_count(duration, period):
    """How many samples :func:`sample_times` returns (a float: it may be beyond any int)."""
    return float(np.floor(float(duration) / float(period) + 1e-9)) + 2.0


def check_sample_count(duration, period, max_samples, cause="the trajectory"):
    """TrajectoryError INVALID_REQUEST (field sample_period) when sampling ``duration`` s at
    ``period`` s would give more than ``max_samples`` samples; None = no bound.

    Checked before any sample is computed: the work and the answer grow with the count (1e9
    samples of a 6-joint arm are 200 GB of floats), so a service refuses them up front.

    >>> check_sample_count(10.0, 0.01, 2000)
    >>> try:
    ...     check_sample_count(1e6, 0.01, 2000, "the requested duration")
    ... except TrajectoryError as error:
    ...     print(error.code, error.details["samples"])
    INVALID_REQUEST 100000002.0
    """
    if max_samples is None:
        return
    count = sample_count(duration, period)
    if count > max_samples:
        raise TrajectoryError("INVALID_REQUEST", f"sample_period: {period:g} s over {cause} of "
                              f"{duration:.6g} s "
                              f"is {count:.4g} samples, more than max_samples {max_samples}; raise "
                              "sample_period or shorten the motion", field="sample_period",
                              samples=count, max_samples=max_samples)


def sample_trajectory(trajectory, period, method, joint_names=(), waypoint_times=None):
    """Sample ``trajectory`` (duration, evaluate) at ``period`` into a samples record."""
    times = sample_times(trajectory.duration, period)
    positions, velocities, accelerations = trajectory.evaluate(times)
    return JointTrajectorySamples(
        times=times, positions=positions, velocities=velocities, accelerations=accelerations,
        method=method, duration=float(trajectory.duration), joint_names=tuple(joint_names),
        waypoint_times=np.zeros(0) if waypoint_times is None else np.asarray(waypoint_times, float))


def concatenate_samples(parts, method, joint_names=()):
    """Join consecutive sample records end to start (the shared instant is kept once)."""
    times, P, V, A, wp = [], [], [], [], [0.0]
    offset = 0.0
    for k, part in enumerate(parts):
        skip = 0 if k == 0 else 1
        times.append(part.times[skip:] + offset)
        P.append(part.positions[skip:])
        V.append(part.velocities[skip:])
        A.append(part.accelerations[skip:])
        offset += part.duration
        wp.append(offset)
    return JointTrajectorySamples(
        times=np.concatenate(times), positions=np.vstack(P), velocities=np.vstack(V),
        accelerations=np.vstack(A), method=method, duration=offset, joint_names=tuple(joint_names),
        waypoint_times=np.array(wp))


class ConcatenatedTrajectory:
    """Trajectories played one after the other (each starts where the previous one ends)."""

    def __init__(self, segments):
        self.segments = list(segments)
        self.starts = np.concatenate(([0.0], np.cumsum([s.duration for s in self.segments])))
        self.duration = float(self.starts[-1])

    def evaluate(self, times):
        times = np.atleast_1d(np.asarray(times, dtype=float))
        index = np.clip(np.searchsorted(self.starts, times, side="right") - 1, 0, len(self.segments) - 1)
        n = None
        out = None
        for k, segment in enumerate(self.segments):
            mask = index == k
            if not np.any(mask):
                continue
            p, v, a = segment.evaluate(times[mask] - self.starts[k])
            if out is None:
                n = p.shape[1]
                out = [np.empty((times.size, n)) for _ in range(3)]
            out[0][mask], out[1][mask], out[2][mask] = p, v, a
        return tuple(out)
