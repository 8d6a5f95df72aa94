"""StampWatch (arm_control/state_stamps.py): the sanity of the stamps the controller's loop is
timed by, against the wall clock of their arrival."""
from arm_control.state_stamps import OK, REFUSED, RESYNC, StampWatch


def test_ordinary_stamps_pass_and_a_lockstep_driver_may_run_ahead_of_the_wall_clock():
    watch = StampWatch(max_jump=1.0, resync_after=1.0)
    wall = 100.0
    for k in range(1000):                 # 2 ms steps, 4x faster than real time
        assert watch.check(0.002 * k, wall) == OK
        wall += 0.0005
    assert watch.check(0.002 * 1000 + 0.9, wall + 0.001) == OK     # within the margin


def test_a_far_future_stamp_is_refused_and_the_next_ordinary_one_passes():
    watch = StampWatch(max_jump=1.0, resync_after=1.0)
    assert watch.check(5.0, 10.0) == OK
    assert watch.check(2e9, 10.01) == REFUSED
    assert "jumps" in watch.reason and watch.refused == 1
    assert watch.check(5.02, 10.02) == OK
    assert watch.refused == 0


def test_a_time_base_that_goes_back_is_taken_after_resync_after_seconds_of_refusals():
    watch = StampWatch(max_jump=1.0, resync_after=1.0)
    assert watch.check(2e9, 10.0) == OK              # the first stamp: nothing to compare it with
    wall, t = 10.0, 0.0
    for _ in range(9):                               # refused for 0.8 s (from 10.1 s to 10.9 s)
        wall, t = wall + 0.1, t + 0.1
        assert watch.check(t, wall) == REFUSED and "stale" in watch.reason
    assert watch.check(t + 0.3, wall + 0.3) == RESYNC     # 1.1 s of refusals
    assert watch.check(t + 0.4, wall + 0.4) == OK    # the new time base from here on


def test_a_stall_of_the_driver_is_no_jump():
    """A real-time driver silent for 3 s: its next stamp is 3 s later, and so is the wall clock."""
    watch = StampWatch(max_jump=1.0, resync_after=1.0)
    assert watch.check(1000.0, 50.0) == OK
    assert watch.check(1003.0, 53.0) == OK
