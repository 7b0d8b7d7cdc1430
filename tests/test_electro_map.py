"""analysis.cable.electro_map on the racetrack's cable: front speed ∝ √D, reach and end-reaching monotone in D,
the D_reach bracket, and pulse pile-up at small D under pacing."""
import math

import numpy as np
import pandas as pd
import pytest

from analysis.cable import electro_map as em

GRID = (0.1, 0.32, 1.0, 3.2, 10.0, 32.0, 100.0, 180.0, 320.0, 1000.0)
BEATS = 6                  # paced beats in the tests (the default map uses 20)


@pytest.fixture(scope="module")
def df():
    return em.table(GRID, beats=BEATS)


def test_speed_scales_with_sqrt_D(df):
    """c/√D is constant within 1 % over D = 0.1 … 1000 (measured: 0.450, spread 0.09 %), including D ≥ 12.5
    where the cable spacing stops scaling with √D (dx = 1); below the bistable Nagumo speed √(D/2)(1 − 2v_a)."""
    assert df["pulse_speed"].notna().all()
    mean, spread = em.sqrt_law(df)
    assert spread < 0.01, df[["D", "speed_over_sqrt_D"]]
    assert 0.43 < mean < 0.47, mean
    assert em.sqrt_law(df, D_min=18)[1] < 0.01            # the fixed-grid range on its own
    nagumo = math.sqrt(0.5) * (1 - 2 * 0.1)
    assert (df["speed_over_sqrt_D"] < nagumo).all()
    assert np.all(np.diff(df["pulse_speed"]) > 0)


def test_reach_monotone_and_bounded(df):
    for col in ("reach_fraction", "reaches_end"):
        assert np.all(np.diff(df[col].to_numpy()) >= 0), df[["D", col]]
    assert df["reach_fraction"].between(0, 1).all()
    small, large = df.iloc[0], df.iloc[-1]
    assert small["D"] == 0.1 and small["reaches_end"] == 0 and small["reach_fraction"] < 0.1
    assert math.isnan(small["time_to_end_beats"])
    assert large["D"] == 1000 and large["reaches_end"] == 1 and large["reach_fraction"] == 1
    assert 0 < large["time_to_end_beats"] < 1
    t_end = df.loc[df["reaches_end"] == 1, "time_to_end_beats"].to_numpy()
    assert np.all(np.diff(t_end) < 0)                     # faster fronts arrive earlier


def test_reach_below_end_grows_like_sqrt_D(df):
    """Before the front meets the end, its one-beat reach from the pacemaker edge grows ∝ √D (self-similar)."""
    r = df[df["reaches_end"] == 0]
    past_edge = r["reach"] - 25.0                         # pacemaker half-width: 25 FHN lengths
    ratio = past_edge / np.sqrt(r["D"])
    assert ratio.max() / ratio.min() - 1 < 0.02, ratio


def test_D_reach_bracket(df):
    lo, hi = em.D_reach(df)
    assert (lo, hi) == (100.0, 180.0)                     # measured: the end is first reached at D ≈ 115
    assert (df.loc[df["D"] <= lo, "reaches_end"] == 0).all()
    assert (df.loc[df["D"] >= hi, "reaches_end"] == 1).all()
    assert list(df["D"]).index(hi) == list(df["D"]).index(lo) + 1
    assert em.D_reach(df[df["D"] <= 100]) is None         # never reaches
    assert em.D_reach(df[df["D"] >= 180]) is None         # already at the smallest D: no bracket
    shuffled = df.sample(frac=1, random_state=0)
    assert em.D_reach(shuffled) == [lo, hi]


def test_pulses_pile_up_at_small_D(df):
    counts = {D: list(map(int, s.split())) for D, s in zip(df["D"], df["pulses_by_beat"])}
    assert all(len(c) == BEATS for c in counts.values())
    assert counts[0.1][-1] > counts[100.0][-1] >= 1
    assert counts[0.1][-1] > counts[0.1][0]               # growing beat to beat: the cable is not periodic yet
    assert df.set_index("D").loc[0.1, "paced_periodic"] == 0
    assert df.set_index("D").loc[100.0, "paced_periodic"] == 1
    assert df.set_index("D").loc[1000.0, "pulses_at_beat_start"] == 0   # absorbed at the end within the beat
    assert (df["pulses_at_beat_start"] == [c[-1] for c in counts.values()]).all()
