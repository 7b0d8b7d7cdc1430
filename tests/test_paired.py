"""Paired differences at the resolved tier (analysis/tier/paired.py): two points that share the grid and the walls'
sub-grid position at each level have a difference whose ladder cancels what they share. Synthetic runs with a known
limit: the shared part cancels, the paired error still holds the true difference when the noise is not shared, the
unpaired terms are added, and a claim that the per-point errors leave open is decided on the pair."""
import math

import numpy as np
import pytest

from analysis.tier import estimate
from analysis.tier import paired
from analysis.tier.offsets import OFFSETS
from analysis.verdicts import claims

LADDER = {128: 4, 160: 4, 192: 2, 240: 1}          # the default tier's ladder and offsets
A, B = ("base", 100.0, 1.0, 1.0), ("base", 0.1, 1.0, 1.0)
LIMIT_A, LIMIT_B = 0.10, 0.07                       # the true difference 0.03


def runs(rng, shared_sd, own_sd, slope=4.0, stat=0.0005):
    """One run per point, N and offset: limit + slope/N (the grid error both points share) + an offset noise of
    sd `shared_sd` the two share (the same walls' position) + an independent one of sd `own_sd`."""
    rows = []
    for n, k in LADDER.items():
        for off in range(k):
            common = slope / n + rng.normal(0, shared_sd)
            for key, limit in ((A, LIMIT_A), (B, LIMIT_B)):
                rows.append({"variant": key[0], "D": key[1], "Wo": key[2], "stiffness": key[3], "N": n,
                             "offset": str(list(OFFSETS[off])), "mean_u_star": limit + common + rng.normal(0, own_sd),
                             "stat_error_u_star": stat, "periodic_tolerance_met": 1.0})
    return rows


DIFF = [(A, 1.0, False), (B, -1.0, False)]


def test_what_the_two_points_share_cancels():
    """A large shared first-order error and shared offset noise, a tiny own noise: each point's error is several
    times the difference, the paired one a small fraction of it, and it holds the true difference."""
    rows = runs(np.random.default_rng(1), shared_sd=0.01, own_sd=0.0003)
    table = estimate.table(rows)
    per_point = float(table.error_u_star.sum())
    p = paired.combine(paired.runs_table(rows), DIFF, table)
    assert per_point > 0.03                                   # summed, they cannot tell 0.10 from 0.07
    assert p["error"] < 0.3 * 0.03 and abs(p["value"] - 0.03) <= p["error"]
    assert p["levels"] == "128/160/192/240" and p["offsets"] == "4/4/2/1"


def test_the_paired_error_holds_the_true_difference_when_nothing_is_shared():
    """Independent offset noise in the two points (nothing to cancel): the paired error still holds the true
    difference in >= 95 % of draws, so pairing never buys a decision the data do not carry."""
    rng = np.random.default_rng(7)
    hits = [abs((p := paired.combine(paired.runs_table(runs(rng, 0.0, 0.004)), DIFF))["value"] - 0.03) <= p["error"]
            for _ in range(200)]
    assert np.mean(hits) >= 0.95


def test_magnitudes_are_taken_run_by_run_and_the_unpaired_terms_add():
    """|U*| per run (a point below zero), and each point's dt error and realisation spread added with its weight."""
    rows = runs(np.random.default_rng(3), 0.0, 0.0, slope=0.0, stat=0.0)
    for r in rows:
        if r["D"] == 0.1:
            r["mean_u_star"] = -r["mean_u_star"]
    rt = paired.runs_table(rows)
    mag = paired.combine(rt, [(A, 0.25, True), (B, -1.0, True)])
    assert mag["value"] == pytest.approx(0.25 * 0.10 - 0.07)
    table = estimate.table(rows).assign(dt_error=0.002, spread_u_star=0.001)
    with_terms = paired.combine(rt, [(A, 0.25, True), (B, -1.0, True)], table)
    assert with_terms["unpaired_error"] == pytest.approx(1.25 * 0.003)
    assert with_terms["error"] == pytest.approx(mag["error"] + 1.25 * 0.003)


def test_points_that_share_fewer_than_two_levels_have_no_paired_estimate():
    rows = [r for r in runs(np.random.default_rng(0), 0.0, 0.0) if not (r["D"] == 0.1 and r["N"] > 128)]
    assert paired.combine(paired.runs_table(rows), DIFF) is None
    assert paired.combine(paired.runs_table(rows), [(("base", 1.0, 1.0, 1.0), 1.0, False)]) is None   # no runs


def test_a_claim_the_per_point_errors_leave_open_is_decided_on_the_pair():
    """Claim a (D = 100 leads at Wo = 1): open on the summed errors, for on the paired difference, and the
    comparison keeps both numbers."""
    rows = runs(np.random.default_rng(1), shared_sd=0.01, own_sd=0.0003)
    table = estimate.table(rows)
    alone = claims.evaluate(table).set_index("claim").loc["a-signed"]
    both = claims.evaluate(table, paired=paired.provider(rows, table)).set_index("claim").loc["a-signed"]
    assert alone.verdict == claims.UNRESOLVED and "paired" not in alone.deciding
    assert both.verdict == claims.SUPPORTED and "paired Δ=+0.03" in both.deciding
    nums = both.comparisons[0]["numbers"]
    assert nums["paired_error"] < 0.01 < nums["per_point_error"]
    assert math.isnan(alone.comparisons[0]["numbers"]["paired"])
