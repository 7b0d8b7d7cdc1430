"""analysis.runs.beats: the statistics of a run computed from its file. Which error applies (periodic residual or
batch means) and what each column means, on synthetic runs whose answers are known."""
import json
import math

import numpy as np
import pytest
import xarray as xr

from analysis.runs.beats import summary
from solver.config import resolve

SAMPLES = 200          # per beat


def synthetic(u_of_t, beats, statistics="auto"):
    """A racetrack-shaped dataset: U*(t) given, everything else trivial."""
    cfg = resolve({"scene": {"type": "racetrack", "beats": {"statistics": statistics}}, "grid": {"n": 64}})
    dt = 1.0 / SAMPLES
    t = np.arange(beats * SAMPLES + 1) * dt
    u = u_of_t(t)
    st = np.linspace(0, 1, 5)
    tb = np.arange(beats + 1.0)
    rng = np.random.default_rng(0)
    ds = xr.Dataset(
        {"u_star": ("time", u), "flux": ("time", 0.1 * u), "occlusion": ("time", 0.3 * np.ones_like(t)),
         "area_change": ("time", -1e-3 * t), "diameter": (("time", "station"), 0.1 * np.ones((len(t), 5))),
         "v_cable": (("beat_time", "cable_node"), rng.random((len(tb), 7))),
         "w_cable": (("beat_time", "cable_node"), rng.random((len(tb), 7))),
         "active_pulses": ("beat_time", np.ones(len(tb))), "muscle_impulse": ("beat_time", 2.0 * tb),
         "muscle_impulse_pacemaker": ("beat_time", 0.5 * tb),
         "muscle_peak_stiffness": ("station", np.full(5, 16.0)),
         "pacemaker_region": ("station", np.array([1, 0, 0, 0, 0], np.int8))},
        coords={"time": t, "beat_time": tb, "station": st, "cable_node": np.arange(7.0)})
    ds.attrs = {"config": json.dumps(cfg), "steps": beats * SAMPLES, "dt": dt, "mu": 0.01, "max_cfl": 0.2,
                "muscle_node_stiffness_max": 1.0}
    return ds


def test_periodic_run_carries_the_residual_not_an_interval():
    """U* = 0.1 + sin(2πt) + a decaying beat mean: periodic after the tolerance is met; the mean is over the
    final `average` beats and its error is the last beat-to-beat change, named residual_u_star."""
    s = summary(synthetic(lambda t: 0.1 + 0.02 * np.exp(-t) + np.sin(2 * np.pi * t), 8))
    assert s["stat_method"] == "periodic residual" and s["periodic_tolerance_met"] == 1
    assert math.isnan(s["ci95_u_star"]) and s["stat_error_u_star"] == s["residual_u_star"]
    means = s["beat_mean_u_star"]
    assert s["residual_u_star"] == pytest.approx(abs(means[-1] - means[-2]), rel=1e-12)
    assert s["beats_in_mean"] == 2 and s["mean_first_beat"] == 6
    assert s["mean_u_star"] == pytest.approx(means[-2:].mean(), rel=1e-9)


def test_non_periodic_run_carries_a_batch_means_interval():
    """Beat means that alternate ±0.2 never meet the tolerance: every beat after the transient enters the mean,
    with a 95 % batch-means half-width (5 batches of 4 beats: every batch mean is 0.1, so the interval is ~0)."""
    s = summary(synthetic(lambda t: 0.1 + 0.2 * (-1.0) ** np.maximum(np.ceil(t - 1e-9) - 1, 0), 21))
    assert s["periodic_tolerance_met"] == 0 and s["stat_method"].startswith("batch_means")
    assert math.isnan(s["residual_u_star"]) and s["stat_error_u_star"] == s["ci95_u_star"]
    assert s["beats_in_mean"] == 20 and s["ci95_u_star"] < 1e-9


def test_batch_interval_matches_the_formula_on_noisy_beats():
    """`statistics: batch`: 20 beats after the transient in 5 batches of 4; half-width t(0.975, 4)·s/√5."""
    rng = np.random.default_rng(1)
    level = rng.normal(0.0, 0.1, 21)
    s = summary(synthetic(lambda t: level[np.minimum(np.ceil(t - 1e-9).astype(int) - 1, 20).clip(0)], 21,
                          statistics="batch"))
    y = level[1:].reshape(5, 4).mean(axis=1)
    assert s["ci95_u_star"] == pytest.approx(2.7764451 * y.std(ddof=1) / math.sqrt(5), rel=1e-6)
    assert s["mean_u_star"] == pytest.approx(level[1:].mean(), rel=1e-9)


def test_run_extras_from_the_file():
    s = summary(synthetic(lambda t: np.sin(2 * np.pi * t), 4))
    assert s["muscle_impulse_last_beat"] == pytest.approx(2.0) and s["impulse_share_pacemaker"] == pytest.approx(0.25)
    assert s["peak_v_pacemaker"] == pytest.approx(2.0) and s["max_occlusion"] == pytest.approx(0.3)
    assert s["area_drift"] == pytest.approx(-4e-3) and s["cells_across_tube"] == pytest.approx(6.4)
    assert s["fhn_periodic"] == 0 and s["fhn_state_change"] > 0


def test_a_run_stopped_while_decaying_carries_the_distance_to_its_limit():
    """Beat means φ_k = 0.1 + 0.3·0.8^k (a slow transient: 6 beats never meet the tolerance): the error of the
    final two-beat mean is its distance to the limit 0.1 that the beat means approach (Aitken on the last three,
    exact for a geometric decay), not the last beat-to-beat change, which is 4.5 times smaller here."""
    u_of_t = lambda t: 0.1 + 0.3 * 0.8 ** np.maximum(np.ceil(t - 1e-9), 1) + np.sin(2 * np.pi * t)
    s = summary(synthetic(u_of_t, 6))
    assert s["periodic_tolerance_met"] == 0 and s["stat_method"] == "decay of the beat means (Aitken)"
    means = s["beat_mean_u_star"]
    distance = abs(s["mean_u_star"] - 0.1)
    assert s["stat_error_u_star"] == pytest.approx(distance, rel=1e-3)
    assert s["stat_error_u_star"] > 4 * abs(means[-1] - means[-2])


def test_beat_means_that_do_not_converge_leave_the_error_unknown():
    from analysis.runs.beats import decay_error
    assert math.isnan(decay_error([0.1, 0.2, 0.35], 2))                      # growing changes: |q| >= 1
    assert math.isnan(decay_error([0.1, 0.2], 2))                            # too few beats to tell
    assert decay_error([0.4, 0.2, 0.1], 2) == pytest.approx(abs(0.15 - 0.0))   # q = 1/2, limit 0
