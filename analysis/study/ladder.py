"""Which grid ladder buys the resolved tier the most per core-hour: every candidate ladder (grid sizes and
sub-grid offsets per size) priced by the cost model on the tier's own run configs, and its error procedure run
on synthetic points calibrated on the tier's measured numbers.

    python -m analysis.study.ladder [--configfile config/config.yaml] [--draws 400] [--out FILE.md]

Synthetic points (`SCENARIOS`): φ(N) = a·(128/N) (first order, φ₀ = 0) with the walls' sub-grid position as a
noise of sd σ(N) = σ₁₂₈·(128/N)^1.5 per run and each run's own statistical error 0.002 (95 %). (a, σ₁₂₈) come from
the offset-spread measurement (analysis/README.md, *Sub-grid position*): the N = 128 → 192 change of the four
measured points' offset means, read as a first-order slope, and their offset sd at N = 128; the exponent 1.5 lies
between the measured drops of the sd from 128 to 192 (factor 0.27–0.69). Each draw runs K offsets per level, forms
the level as the pipeline does (`analysis.tier.offsets.level`; or, `--rules borrowed`, the alternative
`borrowed_levels`), and takes the uncertainty of
`analysis.verification.uncertainty.estimate`; coverage is the share of draws whose error holds φ₀, width the median
error U (in U*). The cost is the tier's own runs (the default study's N = 128 files are paid for by the study)
from `analysis.study.cost.estimate_seconds` of each run's config, over all the tier's points, and the wall time of
`snakemake resolved` from a clean clone adds the rest of its jobs (the budget's total for the configured ladder
minus that ladder's tier runs) on 2 cores, each part times the model's bias measured at its grid size (`bias`).

The rule: among the ladders of at least four levels (three cannot see a ladder that turns: the coverage
bench) whose coverage is >= 0.95 in every scenario and whose wall estimate fits the 2.5 h budget, the one with the
smallest worst-scenario median U."""
import argparse
import copy
import math

import numpy as np
import pandas as pd
import yaml
from scipy import stats

from analysis.study import cost, tier_runs
from analysis.study.plan import resolve_study
from analysis.tier.offsets import level
from analysis.verification.uncertainty import estimate

SCENARIOS = {"D=0.1 Wo=1": (-0.09, 0.010), "D=100 Wo=1": (-0.08, 0.032),
             "D=0.1 Wo=3": (-0.31, 0.068), "D=100 Wo=3": (-0.05, 0.074)}
SD_EXPONENT, RUN_STAT95 = 1.5, 0.002
CANDIDATES = [((128, 192, 288), (1, 1, 1)), ((128, 192, 288), (4, 2, 1)),
              ((128, 160, 192, 240), (1, 1, 1, 1)), ((128, 160, 192, 240), (4, 4, 2, 1)),
              ((128, 160, 200, 256), (4, 2, 1, 1)), ((128, 168, 216, 288), (1, 1, 1, 1)),
              ((128, 168, 216, 288), (4, 2, 1, 1)), ((128, 176, 240, 320), (1, 1, 1, 1)),
              ((128, 192, 288, 432), (1, 1, 1, 1)), ((128, 168, 216, 288), (2, 1, 1, 1)),
              ((128, 168, 216, 288), (4, 1, 1, 1)), ((128, 160, 200, 256), (1, 1, 1, 1)),
              ((128, 160, 200, 256), (2, 1, 1, 1)), ((128, 160, 200, 256), (4, 4, 2, 1))]
MIN_LEVELS = 4                            # Eça & Hoekstra: fewer levels cannot see a ladder that turns
BUDGET_H, CORES = 2.5, 2                  # the tier's budget
# The cost model's bias (measured / model) per tier grid size and for the target's other jobs: `python -m
# analysis.study.budget resolved --measured DIR --by size --before T` on the clean-clone tier of 50ee388
# (128/168/216/288, 4/2/1/1; its 199 run jobs that ended before anything else ran beside it; workflow/README.md).
# Between measured sizes the bias is interpolated linearly in N, outside them it is the nearest one's.
BIAS_BY_N, BIAS_OTHER = {128: 1.44, 168: 1.23, 216: 1.17, 288: 1.34}, 1.46


def bias(n):
    """The cost model's measured / model ratio at grid size n (`BIAS_BY_N`, interpolated in N)."""
    ns = sorted(BIAS_BY_N)
    return float(np.interp(n, ns, [BIAS_BY_N[k] for k in ns]))
K_OWN = 3       # a level with fewer offsets borrows the offset sd of its nearest coarser level with this many


def borrowed_levels(groups):
    """The levels of one point's ladder. groups: (N, means, stat_errors) per grid size, the runs of its offsets.
    A level with K >= K_OWN offsets is `level`. With fewer its own spread is no estimate of the walls' scatter (one
    run has none, two give t(0.975, 1) = 12.7): it takes the offset sd of its nearest coarser level with K >= K_OWN
    offsets (the larger of that and its own, where it has two) with that level's degrees of freedom, so its 95 %
    half-width is √((t·sd/√K)² + rms(s_i)²/K). The sd shrinks with N where it was measured (analysis/README.md), so a
    coarser level's sd bounds a finer one's. The alternative to the pipeline's own rule (`level` per level); the
    bench measured it (analysis/README.md): no coverage gained, wider errors, so the pipeline does not use it.
    Without such a coarser level: `level`. Returns the level dicts in the order given, each with N and, where
    borrowed, borrowed_from (that level's N) and offset_sd_used."""
    out, donor = [], None
    for n, means, errs in sorted(groups, key=lambda g: g[0]):
        lv = {**level(means, errs), "N": int(n), "borrowed_from": math.nan, "offset_sd_used": math.nan}
        k = lv["offsets"]
        if k >= K_OWN:
            donor = (int(n), lv["offset_sd"], k)
        elif donor is not None:
            e = np.asarray(errs, float)
            sd = max(donor[1], 0.0 if k == 1 else lv["offset_sd"])
            spread95 = float(stats.t.ppf(0.975, donor[2] - 1) * sd / math.sqrt(k))
            lv.update(error=math.hypot(spread95, float(np.sqrt(np.mean(e**2) / k))), borrowed_from=donor[0],
                      offset_sd_used=sd)
        out.append(lv)
    return out



RULES = {"own": lambda groups: [level(m, e) for _, m, e in groups], "borrowed": borrowed_levels}


def draw(ns, ks, a, sd128, rng, rule="own"):
    """One synthetic point on ladder ns with ks offsets per level, its levels formed by `rule` (RULES: each level
    from its own offsets, the pipeline's `offsets.level`, or `borrowed_levels`): (value, error) of the estimate."""
    groups = []
    for n, k in zip(ns, ks):
        runs = a * 128.0 / n + rng.normal(0.0, sd128 * (128.0 / n) ** SD_EXPONENT, k) \
            + rng.normal(0.0, RUN_STAT95 / 1.96, k)
        groups.append((n, runs, np.full(k, RUN_STAT95)))
    lv = RULES[rule](groups)
    e = estimate(ns, [x["mean"] for x in lv], [x["error"] for x in lv])
    return e["value"], e["error"]


def skill(ns, ks, draws, seed=1, rule="own"):
    """Per scenario: coverage of φ₀ = 0 and the median error U over `draws` synthetic points."""
    rng = np.random.default_rng(seed)
    out = {}
    for name, (a, sd) in SCENARIOS.items():
        ve = np.array([draw(ns, ks, a, sd, rng, rule) for _ in range(draws)])
        out[name] = (float(np.mean(np.abs(ve[:, 0]) <= ve[:, 1])), float(np.median(ve[:, 1])))
    return out


def tier_core_hours(study, ns, ks, per_size=False):
    """Core-hours of the tier's own runs on ladder ns with ks offsets (the default study's file excluded), by the
    cost model; per_size: a dict {N: core-hours} instead of the sum."""
    cfg = copy.deepcopy(study)
    cfg["resolved"].update(n=list(ns), offsets=list(ks), fine=[])
    hours = dict.fromkeys(ns, 0.0)
    for p, n, i in tier_runs.runs(cfg["resolved"]):
        if not (i == 0 and tier_runs.is_default_run(cfg, n)):
            hours[n] += cost.estimate_seconds(tier_runs.config(cfg, p, n, offset=i)) / 3600
    return hours if per_size else sum(hours.values())


def wall_hours(study, ns, ks, rest_core_h):
    """Wall hours of `snakemake resolved` from a clean clone on CORES: the tier's runs per size times the model's
    measured bias there (`bias`), plus the target's other jobs (rest_core_h, by the model) times BIAS_OTHER."""
    hours = tier_core_hours(study, ns, ks, per_size=True)
    return (sum(bias(n) * h for n, h in hours.items()) + BIAS_OTHER * rest_core_h) / CORES


def table(study, draws=400, candidates=CANDIDATES, rest_core_h=None, rules=("own",)):
    """One row per candidate and level rule (RULES): ladder, offsets, rule, tier core-hours, wall hours of
    `snakemake resolved` (when rest_core_h, the other jobs' core-hours, is given), per-scenario coverage and
    median U, the worst of each, and whether it is chosen (among the pipeline's rule, `own`)."""
    rows = []
    for (ns, ks), rule in ((c, r) for c in candidates for r in rules):
        ch = tier_core_hours(study, ns, ks)
        row = {"ladder": "/".join(map(str, ns)), "offsets": "/".join(map(str, ks)), "rule": rule,
               "tier core-h": round(ch, 2)}
        row["wall h"] = round(wall_hours(study, ns, ks, rest_core_h), 2) if rest_core_h is not None else math.nan
        sk = skill(ns, ks, draws, rule=rule)
        for name, (c, w) in sk.items():
            row[name] = f"{c:.2f} ({w:.3f})"
        row["worst coverage"] = min(c for c, _ in sk.values())
        row["worst median U"] = max(w for _, w in sk.values())
        rows.append(row)
    df = pd.DataFrame(rows)
    ok = ((df["worst coverage"] >= 0.95) & ~(df["wall h"] > BUDGET_H)
          & (df.ladder.str.count("/") + 1 >= MIN_LEVELS) & (df.rule == "own"))
    df["chosen"] = ""
    if ok.any():
        df.loc[df[ok]["worst median U"].idxmin(), "chosen"] = "yes"
    return df


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--configfile", default="config/config.yaml")
    ap.add_argument("--draws", type=int, default=400)
    ap.add_argument("--rest-core-h", type=float, default=None,
                    help="core-hours of the resolved target's other jobs (default: the budget's total for the "
                         "configured ladder, `python -m analysis.study.budget resolved`, minus its tier runs)")
    ap.add_argument("--rules", nargs="+", default=["own"], choices=list(RULES),
                    help="how a level with few offsets gets its error (RULES); the pipeline's is own")
    ap.add_argument("--ladders", nargs="+", help="only these candidates, e.g. 128/160/192/240:4/4/2/1")
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    with open(a.configfile) as fh:
        study = resolve_study(yaml.safe_load(fh))
    rest = a.rest_core_h
    if rest is None:
        from analysis.study import budget
        total = budget.summarise("resolved", budget.plan("resolved", a.configfile), CORES, a.configfile)
        res = study["resolved"]
        rest = float(total["core-hours"]) - tier_core_hours(study, res["n"], tier_runs.offset_counts(res, res["n"]))
    cands = CANDIDATES if not a.ladders else [
        tuple(tuple(int(x) for x in part.split("/")) for part in spec.split(":")) for spec in a.ladders]
    df = table(study, a.draws, cands, rest_core_h=rest, rules=a.rules)
    text = (f"{df.to_markdown(index=False)}\n\nScenario cells: coverage (median U). Other jobs of `snakemake "
            f"resolved`: {rest:.2f} core-h. {a.draws} draws per cell.\n")
    print(text)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text)


if __name__ == "__main__":
    main()
