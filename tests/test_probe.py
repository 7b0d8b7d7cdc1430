"""The machine-speed probe: the cost model's calibration run timed now, as a factor on the model's seconds per
beat, and the budget's estimate scaled by it."""
import json
import math

import numpy as np
import pytest

from analysis.study import budget, cost, probe


def test_the_factor_is_measured_over_the_model_and_refuses_what_is_not_a_time():
    assert probe.speed_factor(cost.SECONDS_PER_BEAT[128]) == 1.0
    assert probe.speed_factor(2 * cost.SECONDS_PER_BEAT[128]) == pytest.approx(2.0)
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="positive number"):
            probe.speed_factor(bad)


def test_seconds_per_beat_are_the_steps_of_one_beat_of_the_calibration_case(monkeypatch):
    """A block timed at 1 ms per step gives the case's steps per beat in ms: at N = 64 the default racetrack's
    dt: auto takes 3581 steps a beat (the structure's target limit; solver/README.md, Speed)."""
    monkeypatch.setattr(probe.bench, "time_steps", lambda model, dt, steps, repeats: 1e-3)
    assert probe.seconds_per_beat(repeats=3, n=64) == pytest.approx(3.581)


def test_the_budget_scales_every_run_by_the_speed_factor():
    jobs = [("simulate", {"est_core_s": "3600"}), ("simulate", {"est_core_s": "7200"}), ("table", {"runtime": "5"})]
    one = budget.summarise("all", jobs, 2)
    two = budget.summarise("all", jobs, 2, speed=2.0)
    assert one["core-hours"] == 3.0 and two["core-hours"] == 6.0
    assert two["wall h on 2 cores"] == 4.0 == two["longest run h"]                   # the longest run binds and two["speed factor"] == 2.0
    assert "speed factor" not in one


def test_a_recorded_reading_holds_its_blocks_and_factor_and_reads_back_as_a_sentence(monkeypatch, tmp_path):
    """record: the median of the blocks over the model's seconds per beat, written whole (no temp file left);
    sentence: that factor and the blocks' range over the model."""
    model = cost.SECONDS_PER_BEAT[probe.PROBE_N]
    monkeypatch.setattr(probe, "block_seconds_per_beat", lambda repeats: np.array([1.5, 2.0, 3.0]) * model)
    path = tmp_path / "probe.json"
    got = probe.record(str(path))
    assert got["speed_factor"] == pytest.approx(2.0) and json.loads(path.read_text()) == got
    assert list(tmp_path.iterdir()) == [path]
    assert "speed factor 2.00 (blocks 1.50–3.00)" in probe.sentence(str(path))
