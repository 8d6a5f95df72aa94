"""A bug the mutation run of lspb.py brought up (issue 14): fastest_lspb_via refused short end
segments it had timed itself. Kept apart from test_trajectory_lspb_contracts.py, whose tests
also pass on the code before the fix (the mutants of that run carry the old code)."""
import numpy as np
import pytest

from arm_control.trajectory.lspb import LSPBVia, fastest_lspb_via
from arm_control.trajectory.records import TrajectoryError


def test_fastest_lspb_via_short_symmetric_ends_are_not_refused():
    """|Δθ| < v²/(2a) on both ends of 0 → e → 2e: t_d = √(2|Δθ|/a) puts the acceleration at its
    minimum 2|Δθ|/t_d², up to roundoff; it used to fail one try in four with 'below the minimum'."""
    rng = np.random.default_rng(45)
    for _ in range(60):
        e, amax = rng.uniform(0.01, 3.0), rng.uniform(0.3, 10.0)
        via = fastest_lspb_via(np.array([[0.0], [e], [2.0 * e]]), 100.0, amax)
        assert via.duration == pytest.approx(2.0 * np.sqrt(2.0 * e / amax), rel=1e-9)


def test_lspb_via_end_blend_margin_is_that_of_f44():
    # 0 → 1 → 2 in 1 s each needs |θ̈| ≥ 2|Δθ|/t_d² = 2: 1e-12 below is the bang–bang move, 1e-11 is refused
    via = LSPBVia([[0.0], [1.0], [2.0]], [1.0, 1.0], 2.0 * (1.0 - 1e-12))
    np.testing.assert_allclose(via.blend_times[:, 0], [1.0, 0.0, 1.0], rtol=0, atol=1e-9)
    with pytest.raises(TrajectoryError, match="below the minimum 2\\|Δθ\\|/t_d² = 2 for segment 0"):
        LSPBVia([[0.0], [1.0], [2.0]], [1.0, 1.0], 2.0 * (1.0 - 1e-11))
