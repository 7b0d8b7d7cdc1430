"""analysis.verdicts.claims: each claim's verdict is computed from the table and flips when one value moves across its error."""
import itertools

import numpy as np
import pandas as pd

from analysis.verdicts import claims

U100 = {0.1: 0.10, 0.8: 0.30, 1.0: 0.28, 10.0: 0.15, 30.0: 0.12}     # D = 100: peak at 0.8, forward everywhere
OTHER = {0.1: 0.005, 1.0: 0.03, 10.0: 0.05}                           # other D: little flow
V_SHAPE = {0.25: 0.05, 0.5: 0.02, 2.0: 0.02, 4.0: 0.03}              # D = 0.1 stiffness sweep (s = 1: 0.005)


def row(D, Wo, u, s=1.0, variant="base", err=0.01):
    r = {"D": D, "Wo": Wo, "stiffness": s, "N": 128, "variant": variant, "mean_u_star": u,
         "stat_error_u_star": err / 2, "resolution_error": err / 2, "error_u_star": err, "reproducible": 1,
         "replicate_mean_u_star": np.nan, "hf_power_fraction": 0.3 if D == 0.1 else 0.05,
         "forward_peaks": 1, "backward_peaks": 1, "backflow_fraction": 0.2 if D == 100 else 0.1}
    if D == 100:
        r.update({0.1: {"forward_peaks": 2, "backward_peaks": 1}, 10.0: {"forward_peaks": 1, "backward_peaks": 2}}
                 .get(Wo, {}))
    return r


def table(sweep=V_SHAPE, sweep_err=0.005):
    rows = []
    for Wo, u in U100.items():
        rows.append(row(100.0, Wo, u))
        rows += [row(D, Wo, v) for D, v in OTHER.items()]
    rows += [row(0.1, 1.0, u, s=s, err=sweep_err) for s, u in sweep.items()]
    df = pd.DataFrame(rows)
    return put(df, 0.1, 1.0, "error_u_star", sweep_err)


def put(df, D, Wo, col, value, s=1.0, variant="base"):
    df = df.copy()
    m = np.isclose(df.D, D) & np.isclose(df.Wo, Wo) & np.isclose(df.stiffness, s) & (df.variant == variant)
    assert m.sum() == 1
    df.loc[m, col] = value
    return df


def verdict(df, claim):
    return claims.evaluate(df).set_index("claim").loc[claim, "verdict"]


def test_baseline_table_supports_every_claim_present():
    v = claims.evaluate(table()).set_index("claim").verdict
    assert (v.drop([c for c in v.index if c.endswith(":fixed_occlusion")]) == "supported").all(), v
    assert (v[[c for c in v.index if c.endswith(":fixed_occlusion")]] == "unresolved").all()


def test_a_flips_and_signed_differs_from_magnitude():
    df = table()
    assert verdict(put(df, 10.0, 10.0, "mean_u_star", 0.145), "a-signed") == "unresolved"   # 0.005 < 0.02
    assert verdict(put(df, 10.0, 10.0, "mean_u_star", 0.20), "a-signed") == "contradicted"
    back = put(df, 1.0, 10.0, "mean_u_star", -0.30)          # a large backward flow at D = 1
    assert verdict(back, "a-signed") == "supported" and verdict(back, "a-magnitude") == "contradicted"
    d = claims.evaluate(back).set_index("claim").loc["a-magnitude", "deciding"]
    assert "Wo=10: |U*|(100)=+0.150±0.010 vs D=1 +0.300±0.010 [against]" in d


def test_b_flips_with_the_little_fraction():
    df, f = table(), claims.LITTLE_FRACTION
    limit, err = f * U100[10.0], 0.01 + f * 0.01                # |U*(0.1)| must stay below limit - err
    assert verdict(put(df, 0.1, 10.0, "mean_u_star", limit - 0.5 * err), "b") == "unresolved"
    assert verdict(put(df, 0.1, 10.0, "mean_u_star", -(limit + 1.5 * err)), "b") == "contradicted"
    assert verdict(put(df, 0.1, 10.0, "mean_u_star", limit - 1.5 * err), "b") == "supported"


def test_c_flips_and_signed_differs_from_magnitude():
    df = table()
    assert verdict(put(df, 100.0, 30.0, "mean_u_star", 0.29), "c-signed") == "unresolved"
    assert verdict(put(df, 100.0, 30.0, "mean_u_star", 0.40), "c-signed") == "contradicted"
    back = put(df, 100.0, 10.0, "mean_u_star", -0.50)
    assert verdict(back, "c-signed") == "supported" and verdict(back, "c-magnitude") == "contradicted"
    assert verdict(put(df, 100.0, 0.1, "mean_u_star", 0.35), "c-signed") == "contradicted"   # lower Wo too
    no_peak = df[~(np.isclose(df.D, 100) & df.Wo.between(0.5, 1.2))]
    v = claims.evaluate(no_peak).set_index("claim").loc["c-signed"]
    assert v.verdict == "unresolved" and "no D=100 run" in v.deciding


def test_d_gain_flips_and_signed_differs_from_magnitude():
    df, thr = table(), claims.GAIN_FRACTION * U100[1.0]        # gain limit; errors 0.005 + 0.005 + 0.0025
    assert verdict(put(df, 0.1, 1.0, "mean_u_star", 0.005 + thr, s=4.0), "d-gain-signed:base") == "unresolved"
    assert verdict(put(df, 0.1, 1.0, "mean_u_star", 0.005 + thr + 0.02, s=4.0),
                   "d-gain-signed:base") == "contradicted"
    back = put(df, 0.1, 1.0, "mean_u_star", -0.20, s=4.0)
    assert verdict(back, "d-gain-signed:base") == "supported"
    assert verdict(back, "d-gain-magnitude:base") == "contradicted"
    assert verdict(put(df, 0.1, 1.0, "mean_u_star", 0.20, s=0.25), "d-gain-signed:base") == "supported"  # s < 1


def test_d_nonlinear_flips_and_variants_are_separate():
    linear = {s: 0.005 + 0.01 * np.log2(s) for s in V_SHAPE}
    assert verdict(table(), "d-nonlinear:base") == "supported"
    assert verdict(table(linear, sweep_err=0.001), "d-nonlinear:base") == "contradicted"
    assert verdict(table(linear, sweep_err=0.01), "d-nonlinear:base") == "unresolved"
    assert verdict(table(V_SHAPE, sweep_err=0.05), "d-nonlinear:base") == "unresolved"
    fo = pd.concat([table(linear, sweep_err=0.001),
                    pd.DataFrame([row(0.1, 1.0, u, s=s, variant="fixed_occlusion", err=0.005)
                                  for s, u in V_SHAPE.items()])], ignore_index=True)
    v = claims.evaluate(fo).set_index("claim").verdict        # fixed_occlusion uses the base stiffness-1 run
    assert v["d-nonlinear:base"] == "contradicted" and v["d-nonlinear:fixed_occlusion"] == "supported"
    assert v["d-gain-signed:fixed_occlusion"] == "supported"


def test_line_misfit_is_the_minimax_line():
    rng = np.random.default_rng(1)
    a, b = np.meshgrid(np.linspace(-4, 4, 161), np.linspace(-4, 4, 161))
    for _ in range(20):
        x, y, e = np.sort(rng.choice(np.linspace(-2, 2, 17), 5, replace=False)), rng.normal(size=5), \
            rng.uniform(0.2, 1, 5)
        z, a0, b0 = claims._line_misfit(x, y, e)
        assert np.isclose(np.max(np.abs(y - a0 - b0 * x) / e), z)
        grid = np.max(np.abs(y[:, None, None] - a - b * x[:, None, None]) / e[:, None, None], axis=0).min()
        assert z <= grid + 1e-9


def test_e_flips_with_the_hf_ratio():
    df = table()
    assert verdict(df, "e") == "supported"
    assert verdict(put(df, 0.1, 10.0, "hf_power_fraction", 0.08), "e") == "unresolved"
    assert verdict(put(df, 0.1, 10.0, "hf_power_fraction", 0.02), "e") == "contradicted"
    assert verdict(df[~np.isclose(df.Wo, 1.0)], "e") == "unresolved"        # a figure's Wo is missing


def test_f_peak_counts_and_the_reversal():
    df = table()
    assert verdict(put(df, 100.0, 0.1, "forward_peaks", 1), "f-forward") == "contradicted"
    assert verdict(put(df, 100.0, 0.1, "forward_peaks", np.nan), "f-forward") == "unresolved"
    same = put(put(df, 100.0, 0.1, "backward_peaks", 2), 100.0, 10.0, "backward_peaks", 1)   # not reversed
    assert verdict(same, "f-forward") == "supported" and verdict(same, "f-backward") == "contradicted"


def test_g_backflow_remains_and_is_less_at_d10():
    df = table()
    assert verdict(put(df, 100.0, 10.0, "backflow_fraction", 0.03), "g-remains") == "unresolved"
    assert verdict(put(df, 100.0, 10.0, "backflow_fraction", 0.005), "g-remains") == "contradicted"
    assert verdict(put(df, 10.0, 0.1, "backflow_fraction", 0.18), "g-less-at-D10") == "unresolved"
    assert verdict(put(df, 10.0, 0.1, "backflow_fraction", 0.30), "g-less-at-D10") == "contradicted"


def test_not_reproducible_or_unknown_error_cannot_decide():
    df = put(table(), 10.0, 10.0, "mean_u_star", 0.20)          # decidedly against ...
    blocked = put(df, 10.0, 10.0, "reproducible", 0)             # ... unless that run is not reproducible
    v = claims.evaluate(blocked).set_index("claim").loc["a-signed"]
    assert v.verdict == "unresolved" and "not reproducible" in v.deciding
    assert verdict(put(table(), 100.0, 10.0, "reproducible", 0), "f-forward") == "unresolved"
    assert verdict(put(df, 10.0, 10.0, "error_u_star", np.nan), "a-signed") == "unresolved"
    assert verdict(put(table(), 100.0, 10.0, "reproducible", -1), "a-signed") == "supported"   # one realisation


def test_missing_columns_make_claims_unresolved():
    df = table()
    v = claims.evaluate(df.drop(columns=["hf_power_fraction", "forward_peaks", "backflow_fraction"]))
    v = v.set_index("claim")
    for c in ("e", "f-forward", "g-remains", "g-less-at-D10"):
        assert v.loc[c, "verdict"] == "unresolved" and "missing column" in v.loc[c, "deciding"]
    assert v.loc["f-backward", "verdict"] == "supported" and v.loc["a-signed", "verdict"] == "supported"
    no_err = claims.evaluate(df.drop(columns=["error_u_star", "resolution_error", "stat_error_u_star"]))
    assert (no_err.set_index("claim").loc[["a-signed", "b", "c-signed"], "verdict"] == "unresolved").all()
    fallback = df.drop(columns=["error_u_star"])                 # error = resolution_error + stat_error_u_star
    assert verdict(fallback, "a-signed") == "supported"
    plain = df[df.stiffness == 1.0].drop(columns=["variant", "stiffness", "reproducible", "N"])
    v = claims.evaluate(plain).set_index("claim")
    assert v.loc["a-signed", "verdict"] == "supported"
    assert v.loc["d-nonlinear:base", "verdict"] == "unresolved" and "stiffness" in v.loc["d-nonlinear:base",
                                                                                         "deciding"]
    assert (claims.evaluate(pd.DataFrame({"D": [100.0], "Wo": [1.0]})).verdict == "unresolved").all()


def test_finest_n_is_used():
    df = table()
    coarse = row(10.0, 10.0, 0.9)
    coarse["N"] = 64
    assert verdict(pd.concat([df, pd.DataFrame([coarse])], ignore_index=True), "a-signed") == "supported"


def test_markdown_has_one_row_per_claim_and_escapes_pipes():
    df = table()
    md = claims.markdown(df)
    lines = md.splitlines()
    assert len(lines) == 2 + len(claims.evaluate(df))
    assert all(l.replace("\\|", "").count("|") == 6 for l in lines)
    assert md == claims.markdown(claims.evaluate(df))
    assert "d-nonlinear:base | " in md and "| supported |" in md
    assert list(itertools.islice(claims.evaluate(df).columns, 5)) == ["claim", "statement", "rule", "verdict",
                                                                       "deciding"]

