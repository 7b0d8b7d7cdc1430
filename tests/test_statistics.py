"""Statistics of a run's mean and its waveform measures: batch-means coverage, peak counts, spectral share,
backflow share, and the error attached to every tabulated mean."""
import math
import os

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT
from analysis.verification.errors import attach, case_errors, dt_errors, resolution_error
from analysis.runs.waveform import backflow_fraction, count_peaks, hf_power_fraction, phase_average
from analysis.runs.beats import batch_means, t975


def ar1(rng, n, phi, mu=0.3):
    x = np.empty(n)
    x[0] = rng.standard_normal() / math.sqrt(1 - phi**2)
    for k in range(1, n):
        x[k] = phi * x[k - 1] + rng.standard_normal()
    return mu + 0.1 * x


@pytest.mark.parametrize("phi", [0.0, 0.6])
def test_batch_means_interval_covers_the_true_mean(phi):
    """20 correlated beat means (AR(1), lag-1 correlation phi): the 95 % batch-means interval covers the true
    mean in >= 92 % (phi = 0) and >= 85 % (phi = 0.6; 0.88 measured) of 600 trials, where the naive interval
    (every beat independent) covers < 80 %."""
    rng = np.random.default_rng(3)
    hit = naive = 0
    trials = 600
    for _ in range(trials):
        x = ar1(rng, 20, phi)
        m, half, b, nb = batch_means(x)
        hit += abs(m - 0.3) <= half
        naive += abs(x.mean() - 0.3) <= t975(19) * x.std(ddof=1) / math.sqrt(20)
    assert (0.92 if phi == 0 else 0.85) <= hit / trials <= 0.99, hit / trials
    if phi > 0:
        assert naive / trials < 0.8 and hit > naive


def test_t_quantiles():
    assert t975(1) == pytest.approx(12.706, abs=1e-3) and t975(4) == pytest.approx(2.776, abs=1e-3)
    assert t975(9) == pytest.approx(2.262, abs=1e-3) and abs(t975(1000) - 1.962) < 1e-3


def test_peak_count_of_one_and_two_humps():
    ph = (np.arange(200) + 0.5) / 200
    one = np.exp(-((ph - 0.4) / 0.08) ** 2) - 0.2
    two = one + np.exp(-((ph - 0.75) / 0.06) ** 2)
    assert count_peaks(one) == 1 and count_peaks(two) == 2
    assert count_peaks(two + 0.02 * np.sin(2 * np.pi * 40 * ph)) == 2    # ripple below 10 % prominence
    assert count_peaks(-one) == 1 and count_peaks(-np.abs(one) - 1) == 0   # peaks must be positive


def test_high_frequency_power_share_and_backflow():
    t = np.arange(4000) / 1000.0                                 # 4 beats, 1000 samples per beat
    u = np.sin(2 * np.pi * t) + 0.1 * np.sin(2 * np.pi * 10 * t)
    assert hf_power_fraction(u, t, 5) == pytest.approx(0.01 / 1.01, rel=1e-3)
    assert hf_power_fraction(np.sin(2 * np.pi * 3 * t), t, 5) < 1e-6
    assert backflow_fraction(np.sin(2 * np.pi * t)) == pytest.approx(0.5, abs=1e-3)
    assert backflow_fraction(np.abs(np.sin(2 * np.pi * t))) == 0.0
    w = phase_average(t, u, 50)
    assert np.allclose(w, np.interp((np.arange(50) + 0.5) / 50, t[:1000], u[:1000]), atol=0.08)


def conv_table():
    rows = []
    for D, Wo, means, dt_means in ((100.0, 1.0, [0.00, 0.12, 0.13], [0.12, 0.125, 0.126]),
                                   (0.1, 1.0, [-0.03, -0.04, -0.02], [-0.04, -0.041, -0.041]),
                                   (100.0, 10.0, [None, -0.5, -0.2], [-0.5])):
        case = f"D={D:g}, Wo={Wo:g}"
        for N, m in zip((64, 128, 256), means):
            if m is not None:
                rows.append({"case": case, "D": D, "Wo": Wo, "path": "N", "level": N, "N": N, "mean_u_star": m,
                             "err_mean_vs_richardson": abs(m - means[-1])})
        for lvl, m in zip((1.0, 2.0, 4.0), dt_means):
            rows.append({"case": case, "D": D, "Wo": Wo, "path": "dt", "level": lvl, "N": 128, "mean_u_star": m,
                         "err_mean_vs_richardson": abs(m - dt_means[-1])})
    return pd.DataFrame(rows)


def test_resolution_error_uses_the_next_higher_wo_then_the_nearest_d():
    cases = case_errors(conv_table(), 128)
    assert resolution_error(100.0, 1.0, cases) == (pytest.approx(0.01 + 0.006), "D=100, Wo=1")
    assert resolution_error(1.0, 0.3, cases)[1] == "D=0.1, Wo=1"      # nearest D in log: 1 decade vs 2
    assert resolution_error(10.0, 1.0, cases)[1] == "D=100, Wo=1"
    assert resolution_error(0.1, 3.0, cases) == (pytest.approx(0.3), "D=100, Wo=10")  # Wo = 3 bounded by Wo = 10
    e, case = resolution_error(100.0, 30.0, cases)
    assert math.isnan(e) and case.startswith("none")


def test_a_case_is_placed_by_its_d_and_wo_columns_not_by_its_label():
    """The case label is only a name: one that does not spell D and Wo (a variant case, say) is placed by the
    table's D and Wo columns all the same."""
    conv = conv_table()
    conv["case"] = conv.case + " (wide box)"
    cases = case_errors(conv, 128).set_index("case")
    assert cases.loc["D=100, Wo=1 (wide box)", ["D", "Wo"]].tolist() == [100.0, 1.0]
    assert cases.loc["D=100, Wo=1 (wide box)", "error"] == pytest.approx(0.01 + 0.006)
    assert dt_errors(conv).set_index("case").loc["D=0.1, Wo=1 (wide box)", "error"] == pytest.approx(0.001)


def test_attach_errors_and_reproducibility():
    df = pd.DataFrame({"D": [100.0, 100.0, 0.1], "Wo": [1.0, 10.0, 10.0], "stiffness": 1.0,
                       "mean_u_star": [0.13, -0.5, 0.2], "stat_error_u_star": [0.002, 0.1, 0.05],
                       "replicate_mean_u_star": [np.nan, -0.45, -0.3], "replicate_stat_error_u_star": [np.nan, 0.1, 0.05]})
    out = attach(df, conv_table(), 128)
    assert list(out.reproducible) == [-1, 1, 0]
    assert out.error_u_star.iloc[0] == pytest.approx(0.016 + 0.002)
    assert out.error_u_star.iloc[1] == pytest.approx(0.3 + 0.1)


def test_the_finest_convergence_data_replace_the_n_path():
    """With the opt-in N = 512 table, a case's error comes from 128/256/512 (here converging at order 2 towards
    0.13: error of N = 128 = its distance to the Richardson limit), the dt path and other cases unchanged."""
    from analysis.verification.convergence import richardson
    from analysis.verification.errors import with_fine
    means = [0.13 - 0.016, 0.13 - 0.004, 0.13 - 0.001]
    p, lim = richardson(means, [128, 256, 512])
    fine = pd.DataFrame({"case": "D=100, Wo=1", "D": 100.0, "Wo": 1.0, "level": [128, 256, 512], "N": [128, 256, 512],
                         "mean_u_star": means, "err_mean_vs_richardson": [abs(m - lim) for m in means]})
    cases = case_errors(with_fine(conv_table(), fine), 128)
    assert p == pytest.approx(2.0) and lim == pytest.approx(0.13)
    row = cases.set_index("case").loc["D=100, Wo=1"]
    assert row.error == pytest.approx(0.016 + 0.006) and row.levels == "N=128/256/512"
    assert cases.set_index("case").loc["D=0.1, Wo=1"].error == pytest.approx(0.02 + 0.001)   # unchanged


def test_statistical_case_error_includes_the_uncertainty_of_the_difference():
    """A convergence case of a non-periodic flow compares two batch-means estimates: its resolution error is
    |Δ| + √(c_N² + c_ref²), so a difference that is small by chance does not shrink the error bars; periodic
    cases keep the measured difference."""
    conv = conv_table().assign(stat_error_u_star=0.002, stat_method="periodic residual")
    wo10 = conv.case == "D=100, Wo=10"
    conv.loc[wo10, "stat_method"] = "batch_means (batch 4 beats, 5 batches)"
    conv.loc[wo10 & (conv.N == 128), "stat_error_u_star"] = 0.18
    conv.loc[wo10 & (conv.N == 256) & (conv.path == "N"), "stat_error_u_star"] = 0.24
    cases = case_errors(conv, 128).set_index("case")
    assert cases.loc["D=100, Wo=10", "error"] == pytest.approx(0.3 + 0.3)      # |Δ| + hypot(0.18, 0.24)
    assert cases.loc["D=100, Wo=1", "error"] == pytest.approx(0.01 + 0.006)    # periodic: no extra term


@pytest.mark.parametrize("ns", [[128, 192, 288], [128, 192, 256]])
def test_richardson_takes_the_ladders_own_ratios(ns):
    """phi = 0.1 + 3/N: order 1 and the limit 0.1 on a ratio-1.5 ladder and on one of unequal ratios (a
    ratio-2 formula gives 0.1078 on 128/192/256)."""
    from analysis.verification.convergence import richardson
    p, lim = richardson([0.1 + 3.0 / n for n in ns], ns)
    assert p == pytest.approx(1.0, abs=1e-9) and lim == pytest.approx(0.1, abs=1e-12)


def test_study_run_lengths_are_beats_of_the_study_frequency():
    """A study at f = 0.554 per time unit (config/ciona.yaml's Ciona heart, SI seconds): a 3-beat convergence
    run lasts 3/f, a quarter-beat stability probe 0.25/f; at the default f = 1 the times are the beat counts."""
    import yaml
    from analysis.study.grid import beat_period, convergence_case
    from analysis.study.plan import resolve_study
    cfg = resolve_study(yaml.safe_load(open(os.path.join(ROOT, "config", "ciona.yaml"))))
    f = cfg["base"]["scene"]["frequency"]
    assert f == pytest.approx(0.554, abs=1e-3) and beat_period(cfg) == pytest.approx(1 / f)
    case = {"beats": 3, "n": [], "dt_factors": [], "statistics": None}
    keys = convergence_case({**cfg, "convergence": {**cfg["convergence"], "beats": 3}}, case, 128)["keys"]
    assert keys["time.t_end"] == pytest.approx(3 / f) and keys["scene.beats.min"] == 3
    default = resolve_study(yaml.safe_load(open(os.path.join(ROOT, "config", "config.yaml"))))
    assert beat_period(default) == 1.0
    assert convergence_case(default, case, 128)["keys"]["time.t_end"] == 3.0
