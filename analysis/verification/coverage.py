"""The coverage bench of the error procedure: synthetic grid ladders with a known limit φ₀ = 0, noise added per
level, and how often the stated error of `analysis.verification.uncertainty.estimate` holds φ₀.

    python -m analysis.verification.coverage [--draws 400] [--seed 1] [--out FILE.md] [--quick] [--noises 3 10 15]

Shapes (cell size h relative to the finest level, h₁ = 1; each ladder scaled so that the finest pair's true
difference |φ(h₂) − φ(h₁)| is 1):
* `p=q`: φ = h^q, pure power of order q (0.5 … 2.5);
* `turn inside`: φ = h − c h², turning at the ladder's geometric middle (the sequence is not monotone);
* `turn beyond`: the same turning at 1.5 × the coarsest h (monotone, curved);
* `apparent 3`: c chosen so that the finest three levels' apparent order ln|ε₂₁/ε₃₂| / ln r is 2.9.
Noise: every level gets Gaussian noise of standard deviation `noise` × the finest true difference, and its 95 %
half-width 1.96 sd is passed as the level's statistical error, as the pipeline passes its levels' errors. Per cell
(shape, noise, levels, ratio): the coverage (share of draws with |φ₁ − φ₀| <= U) and the median width
U / |φ₁,true − φ₀|."""
import argparse
import math

import numpy as np
import pandas as pd

from analysis.verification.uncertainty import estimate

ORDERS = (0.5, 1.0, 1.5, 2.0, 2.5)
TURNS = ("turn inside", "turn beyond", "apparent 3")
SHAPES = tuple(f"p={q:g}" for q in ORDERS) + TURNS
NOISES = (0.0, 0.1, 0.3, 0.6, 1.0)
HIGH_NOISES = (3.0, 10.0, 15.0)     # the resolved tier's own levels: offset noise up to 13.5x the finest difference
LEVELS = (3, 4, 5, 7)
RATIOS = (1.25, 1.5, 2.0)
GOAL = 0.95


def truth(shape, levels, ratio):
    """(grid sizes, true φ at each level, finest first), scaled so the finest pair differs by 1; φ₀ = 0."""
    h = ratio ** np.arange(levels, dtype=float)
    if shape.startswith("p="):
        phi = h ** float(shape[2:])
    else:
        if shape == "turn inside":
            turn = math.sqrt(h[0] * h[-1])
        elif shape == "turn beyond":
            turn = 1.5 * h[-1]
        else:                                   # apparent three-level order 2.9 on the finest three
            a = ratio**1.9
            turn = ((ratio + 1) * (a - ratio)) / (a - 1) / 2
        phi = h - h**2 / (2 * turn)
    phi = phi / abs(phi[1] - phi[0])
    ns = np.round(1000.0 / h, 6)
    return ns, phi


def cell(shape, noise, levels, ratio, draws, rng):
    ns, phi = truth(shape, levels, ratio)
    k = 1 if noise == 0 else draws
    hit, width = np.zeros(k, bool), np.zeros(k)
    for i in range(k):
        obs = phi + rng.normal(0.0, noise, len(phi)) if noise else phi
        e = estimate(ns, obs, 1.96 * noise)
        hit[i] = abs(obs[0]) <= e["error"]
        width[i] = e["error"] / abs(phi[0])
    return {"shape": shape, "noise": noise, "levels": levels, "ratio": ratio, "draws": k,
            "coverage": float(hit.mean()), "median_width": float(np.median(width))}


def bench(shapes=SHAPES, noises=NOISES, levels=LEVELS, ratios=RATIOS, draws=400, seed=1):
    """One row per cell of the matrix (a fixed seed: the table repeats)."""
    rng = np.random.default_rng(seed)
    return pd.DataFrame([cell(s, n, L, r, draws, rng) for s in shapes for n in noises for L in levels
                         for r in ratios])


def markdown(df):
    """Coverage (median width) per cell: a row per shape and noise, a column per levels × ratio."""
    df = df.assign(col=[f"{L} @ {r:g}" for L, r in zip(df.levels, df.ratio)],
                   text=[f"{c:.2f} ({w:.1f})" for c, w in zip(df.coverage, df.median_width)])
    t = df.pivot_table(index=["shape", "noise"], columns="col", values="text", aggfunc="first", sort=False)
    t = t[[f"{L} @ {r:g}" for L in sorted(set(df.levels)) for r in sorted(set(df.ratio))]]
    low = df[df.coverage < GOAL]
    lines = [t.reset_index().to_markdown(index=False), "",
             f"{len(df)} cells; coverage >= {GOAL:g} in {len(df) - len(low)}; lowest "
             f"{df.coverage.min():.3f} ({', '.join(f'{r.shape} noise {r.noise:g} {r.levels} levels @ {r.ratio:g}' for r in low.itertuples()) or 'none below the goal'})."]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--draws", type=int, default=400)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="levels 4 and 5, ratio 1.5 only")
    ap.add_argument("--noises", type=float, nargs="+", help=f"noise levels (x the finest true difference; default "
                    f"{' '.join(f'{x:g}' for x in NOISES)}; the tier's range: {' '.join(f'{x:g}' for x in HIGH_NOISES)})")
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    kw = {"levels": (4, 5), "ratios": (1.5,)} if a.quick else {}
    if a.noises:
        kw["noises"] = tuple(a.noises)
    text = markdown(bench(draws=a.draws, seed=a.seed, **kw))
    print(text)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text + "\n")


if __name__ == "__main__":
    main()
