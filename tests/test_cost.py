"""The cost model: log-log interpolation of the measured seconds per beat, and the runtime requests."""
import math

import pytest

from analysis.study import cost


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


def test_a_beat_at_frequency_f_takes_1_over_f_and_t_end_holds_t_end_f_beats():
    toy = {64: 1.0, 128: 8.0}
    raw = {"grid": {"n": 128}, "time": {"t_end": 3.0}, "scene": {"frequency": 2.0, "beats": {"min": 3}}}
    assert cost.beat_seconds(raw, toy) == pytest.approx(4.0)               # same step, half the time per beat
    assert cost.max_beats(raw) == pytest.approx(6.0)                        # t_end is a time: 6 beats at f = 2
    assert cost.expected_beats(raw) == pytest.approx(3 + cost.EXTRA_BEATS)  # not capped at t_end = 3
    assert cost.estimate_seconds(raw, toy) == math.ceil((3 + cost.EXTRA_BEATS) * 4.0)
    batch = {"grid": {"n": 128}, "time": {"t_end": 10.0}, "scene": {"frequency": 0.5, "beats": {"statistics": "batch"}}}
    assert cost.expected_beats(batch) == pytest.approx(5.0) and cost.beat_seconds(batch, toy) == pytest.approx(16.0)


def test_defaults_come_from_the_solver_schema(monkeypatch):
    """A changed schema default changes the cost: the model repeats none of them."""
    from solver.config import COMMON
    from solver.scenes import SCENES
    sc = SCENES["racetrack"].SCHEMA
    monkeypatch.setattr(COMMON["grid"]["n"], "default", 64)
    monkeypatch.setattr(COMMON["time"]["t_end"], "default", 2.0)
    monkeypatch.setattr(sc["beats"]["min"], "default", 1)
    monkeypatch.setattr(sc["frequency"], "default", 0.5)
    toy = {64: 1.0, 128: 8.0}
    assert cost.cells({}) == (64, 64)
    assert cost.max_beats({}) == pytest.approx(1.0)                         # 2 time units at f = 0.5
    assert cost.expected_beats({}) == pytest.approx(1.0)                    # min(1 + 1.6, 1)
    assert cost.beat_seconds({}, toy) == pytest.approx(2.0)
    monkeypatch.setattr(COMMON["time"]["t_end"], "default", 20.0)
    assert cost.expected_beats({}) == pytest.approx(1 + cost.EXTRA_BEATS)


def test_a_stiffer_tube_costs_sqrt_stiffness_more_per_beat_with_auto_dt_only():
    base = {"scene": {"type": "racetrack"}, "grid": {"n": 288, "height": 0.625}}
    one = cost.beat_seconds(base)
    four = cost.beat_seconds({**base, "scene": {"type": "racetrack", "stiffness": 4.0}})
    soft = cost.beat_seconds({**base, "scene": {"type": "racetrack", "stiffness": 0.25}})
    assert four == pytest.approx(2.0 * one) and soft == pytest.approx(one)    # measured 1.99x at N = 288
    fixed = {**base, "time": {"dt": 1e-5}}
    assert cost.beat_seconds({**fixed, "scene": {"type": "racetrack", "stiffness": 4.0}}) == \
        pytest.approx(cost.beat_seconds(fixed))
