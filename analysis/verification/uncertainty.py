"""Numerical uncertainty of one grid ladder by least squares: Eça & Hoekstra 2014 (J. Comput. Phys. 262, 104–130),
adapted to a formally first-order method (immersed boundaries are first order near the interface).

`estimate(ns, means, stat_errors)` takes the levels' grid sizes N_i (cell size h_i = N_finest / N_i, the finest 1),
their means φ_i and the 95 % statistical half-widths s_i the pipeline gives each level (periodicity residual,
batch-means interval, or the sub-grid offsets' spread), and returns the finest level's value with an error U
meant to hold the grid-converged value φ₀ in 95 % of cases. `python -m analysis.verification.coverage` measures
that claim on synthetic ladders with a known φ₀ and decided every choice below.

With four or more levels (Eça & Hoekstra):
* fits φ₀ + αh^p (p free), φ₀ + αh, φ₀ + αh², φ₀ + α₁h + α₂h², each unweighted and weighted (w_i ∝ 1/h_i);
  scatter σ = √(Σ nw_i (φ_i − φ_fit,i)² / (n − n_par)), data range Δφ = (φ_max − φ_min)/(n − 1);
* the free-order fit (the weighting of smaller σ) is used when its order is in P_FREE (0.5 ≤ p ≤ 2); above it
  the smaller-σ of the h and h² fits; below 0.5 (or no fit with p > 0) the smaller-σ of the h, h² and h + h² fits;
* first-order adaptation: the discretisation error ε = |φ_fit(h₁) − φ₀| is the largest among the fits the
  levels' own noise cannot reject (χ² of the residuals at 95 %: that choice, the free order, αh^0.5, αh,
  α₁h + α₂h²), so a higher-order fit narrows the band only when the data reject the first-order ones; a choice
  the data reject gives way to the kept fit of least σ. Fs = 1.25 only when the order is within FS_ORDER of the
  formal order 1 and σ < Δφ, else Fs = 3;
* U = Fs·ε + σ + |φ₁ − φ_fit(h₁)| when σ < Δφ, else 3(σ/Δφ)(ε + σ + |φ₁ − φ_fit(h₁)|).

With two or three levels no order is trusted: Fs = 3 at the formal order on the largest neighbour difference of
the ladder, U = 3·max|φ_{i+1} − φ_i| / (r − 1) (Roache: "revert to p_th and Fs = 3").

The statistical half-widths enter twice: the finest level's own s₁ is added (its value is one noisy draw), and
the fitted φ₀'s 95 % noise (least-squares propagation of s_i/1.96) is added in quadrature with it."""
import math

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.stats import chi2

FORMAL_ORDER = 1.0
P_FREE = (0.5, 2.0)         # the free-order fit is trusted in this range of p
FS_ORDER = 0.5              # Fs = 1.25 only for |p - formal| <= this (and sigma < data range)
FS_LOW, FS_HIGH = 1.25, 3.0
MODELS = {"h": (1.0,), "h2": (2.0,), "h+h2": (1.0, 2.0), "h^0.5": (0.5,)}


def _design(h, powers):
    return np.column_stack([np.ones_like(h)] + [h**q for q in powers])


def _weights(h, weighted):
    """Eça & Hoekstra's nw_i: 1 unweighted, n·w_i with w_i = (1/h_i)/Σ(1/h_j) weighted."""
    if not weighted:
        return np.ones_like(h)
    w = (1.0 / h) / np.sum(1.0 / h)
    return len(h) * w


def _linear(h, phi, powers, weighted):
    A, nw = _design(h, powers), _weights(h, weighted)
    sw = np.sqrt(nw)
    coef = np.linalg.lstsq(A * sw[:, None], phi * sw, rcond=None)[0]
    return coef, A @ coef, A, nw


def _fit(name, h, phi, weighted, noise_sd):
    """One least-squares fit: phi0, fitted values, order, scatter sigma and the 95 % noise of phi0."""
    n = len(h)
    if name == "free":
        def ssr(p):
            _, f, _, nw = _linear(h, phi, (p,), weighted)
            return float(np.sum(nw * (phi - f) ** 2))
        grid = np.geomspace(0.05, 8.0, 60)
        k = int(np.argmin([ssr(p) for p in grid]))
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        p = float(minimize_scalar(ssr, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12}).x)
        powers, n_par = (p,), 3
    else:
        powers = MODELS[name]
        p, n_par = (powers[0] if len(powers) == 1 else math.nan), len(powers) + 1
    coef, fitted, A, nw = _linear(h, phi, powers, weighted)
    dof = n - n_par
    sigma = math.sqrt(float(np.sum(nw * (phi - fitted) ** 2)) / dof) if dof > 0 else math.inf
    # least-squares propagation of independent level noise (sd noise_sd) to phi0
    M = np.linalg.pinv(A * np.sqrt(nw)[:, None]) * np.sqrt(nw)[None, :]
    phi0_sd = float(np.sqrt(np.sum((M[0] * noise_sd) ** 2)))
    return {"model": name, "weighted": weighted, "phi0": float(coef[0]), "fitted": fitted, "order": p,
            "sigma": sigma, "epsilon": abs(float(fitted[0]) - float(coef[0])), "phi0_noise95": 1.96 * phi0_sd}


def _rejects(fit, phi, sd):
    """Whether the level noise (sd per level) makes `fit` implausible: chi-square of its residuals above the 95 %
    quantile of its degrees of freedom (noise-free data: any residual beyond 1e-6 of the ladder's smallest step rejects)."""
    dof = max(len(phi) - (3 if fit["model"] in ("free", "h+h2") else 2), 1)
    scale = max(float(np.min(np.abs(np.diff(phi)))), 1e-300)          # the smallest step of the ladder
    with np.errstate(over="ignore"):                                    # a flat noise-free ladder: z = inf, rejects
        z = (phi - fit["fitted"]) / np.maximum(sd, 1e-6 * scale)
        return float(np.sum(z**2)) > chi2.ppf(0.95, dof)


def _best(fits):
    return min(fits, key=lambda f: f["sigma"])


def estimate(ns, means, stat_errors=0.0):
    """The finest level's value and its 95 % error from a ladder (any order of levels). Returns a dict: value,
    error, fs, order (of the chosen fit; NaN for fixed-order fits with two terms), model (the chosen fit:
    free / h / h2 / h+h2 / formal with two or three levels), weighted, epsilon, sigma, data_range, phi0,
    band (the error's discretisation part), stat_error (its statistical part), levels_used, checks."""
    order = np.argsort(-np.asarray(ns, float))                  # finest first
    n_arr = np.asarray(ns, float)[order]
    phi = np.asarray(means, float)[order]
    s95 = np.broadcast_to(np.asarray(stat_errors, float), (len(phi),))[order]
    if len(phi) < 2:
        raise ValueError("an uncertainty estimate needs at least two levels")
    if len(set(n_arr)) != len(n_arr):
        raise ValueError(f"levels {sorted(int(x) for x in n_arr)} repeat a grid size")
    h = n_arr[0] / n_arr
    s1 = float(s95[0])
    out = {"value": float(phi[0]), "levels_used": len(phi), "data_range": float(np.ptp(phi)) / (len(phi) - 1)}
    if len(phi) < 4:
        r = float(np.min(h[1:] / h[:-1]))
        diff = float(np.max(np.abs(np.diff(phi))))
        band = FS_HIGH * diff / (r**FORMAL_ORDER - 1)
        stat = float(np.sqrt(np.sum(s95**2)))                 # every level's noise can move the differences
        out.update(error=band + stat, band=band, fs=FS_HIGH, order=math.nan, model="formal", weighted=False,
                   epsilon=band / FS_HIGH, sigma=math.nan, phi0=math.nan, stat_error=stat,
                   checks=f"{len(phi)} levels: Fs {FS_HIGH:g} at the formal order {FORMAL_ORDER:g} on the largest "
                          f"neighbour difference {diff:.3g}")
        return out
    sd = s95 / 1.96
    free = [f for f in (_fit("free", h, phi, w, sd) for w in (False, True)) if f["order"] > 0]
    p = _best(free)["order"] if free else math.nan
    if free and P_FREE[0] <= p <= P_FREE[1]:
        chosen = _best(free)
    elif free and p > P_FREE[1]:
        chosen = _best([_fit(m, h, phi, w, sd) for m in ("h", "h2") for w in (False, True)])
    else:
        chosen = _best([_fit(m, h, phi, w, sd) for m in ("h", "h2", "h+h2") for w in (False, True)])
    # first-order adaptation: the error is the largest among the error models the data cannot reject
    models = [chosen] + free + [_fit(m, h, phi, w, sd) for m in ("h^0.5", "h", "h+h2") for w in (False, True)]
    kept = [f for f in models if not _rejects(f, phi, sd)] or models
    eps = max(f["epsilon"] for f in kept)
    if not any(f is chosen for f in kept):     # the data reject Eça & Hoekstra's choice: the best kept fit
        chosen = _best(kept)
    sigma, rng = chosen["sigma"], out["data_range"]
    fs = FS_LOW if (math.isfinite(p) and abs(p - FORMAL_ORDER) <= FS_ORDER and sigma < rng) else FS_HIGH
    gap = abs(float(phi[0]) - float(chosen["fitted"][0]))
    band = fs * eps + sigma + gap if sigma < rng else FS_HIGH * (sigma / max(rng, 1e-300)) * (eps + sigma + gap)
    stat = math.hypot(s1, chosen["phi0_noise95"])
    out.update(error=band + stat, band=band, fs=fs, order=p, model=chosen["model"], weighted=chosen["weighted"],
               epsilon=eps, sigma=sigma, phi0=chosen["phi0"], stat_error=stat,
               checks=f"fit {chosen['model']}{' weighted' if chosen['weighted'] else ''} (free order p = {p:.2f}); "
                      f"sigma {sigma:.3g} {'<' if sigma < rng else '>='} data range {rng:.3g}; Fs {fs:g}")
    return out
