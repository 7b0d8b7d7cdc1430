"""The cost model: log-log interpolation of the measured seconds per beat, and the runtime requests."""
import math

import pytest

from analysis import cost


def test_power_law_is_reproduced_between_and_beyond_the_levels():
    toy = {64: 1.0, 128: 8.0, 256: 64.0}                  # cost ∝ N³
    for n in (48, 64, 100, 181, 256, 512):
        assert cost.seconds_per_beat(n, toy) == pytest.approx((n / 64) ** 3, rel=1e-12)


def test_piecewise_slopes_follow_each_interval():
    toy = {64: 1.0, 128: 4.0, 256: 64.0}                  # N² then N⁴
    assert cost.seconds_per_beat(90.5, toy) == pytest.approx((90.5 / 64) ** 2, rel=1e-12)
    assert cost.seconds_per_beat(181, toy) == pytest.approx(4.0 * (181 / 128) ** 4, rel=1e-12)


def test_run_and_request():
    toy = {64: 1.0, 128: 8.0}
    raw = {"grid": {"n": 128}, "time": {"t_end": 21.0, "dt_scale": 0.5}}
    assert cost.run_seconds(raw, toy) == pytest.approx(21 * 8.0 / 0.5)
    assert cost.request_minutes(raw, toy) == cost.MIN_REQUEST_MIN + math.ceil(cost.REQUEST_MARGIN * 336 / 60)
    assert cost.seconds_per_beat(128) == cost.SECONDS_PER_BEAT[128]       # the measured table itself
