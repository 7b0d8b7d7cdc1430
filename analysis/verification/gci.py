"""Grid convergence index (Roache 1998), by the procedure of Celik et al. 2008 (J. Fluids Eng. 130, 078001).
Its observed order serves `convergence.richardson`; the GCI itself is the former tier rule, kept as the reference
the coverage bench rejects (tests/test_uncertainty.py); the tier's error is `uncertainty.estimate`.

On levels refined by a constant ratio r (grid sizes N₁ < N₂ < N₃, means φ₁, φ₂, φ₃; φ₃ the finest):

* ε₂₁ = φ₂ − φ₁, ε₃₂ = φ₃ − φ₂; the three levels are *monotone* when ε₂₁·ε₃₂ > 0 (Celik's s = +1),
  *oscillatory* when the differences change sign.
* observed order p = |ln|ε₂₁/ε₃₂| + q(p)| / ln r (Celik's eqs. 3–4; q(p) = 0 at a constant ratio, solved by
  fixed-point iteration otherwise; r the finer pair's ratio), extrapolated value φ_ext = (r^p φ₃ − φ₂)/(r^p − 1).
* GCI_fine = Fs·|ε₃₂|/(r^p − 1): the band around the finest level φ₃ that holds the grid-converged value. It is
  written here in absolute form: U* passes through zero, so Celik's relative form |ε/φ₃| would be meaningless.

The safety factor Fs (Roache): 1.25 when three levels are monotone and the observed order is plausible for
this method; 3 otherwise (two levels, oscillatory, an implausible order, or a failed validation), with the
method's formal order. PLAUSIBLE = [0.5, 3]: the immersed boundary with a regularised delta is formally first
order at the sharp interface (FORMAL_ORDER), the fluid second order, so an observed order between the two is
expected; 0.5 admits a convergence rate that is still sub-first-order (its band 1/(r^p − 1) is then 4.5× the
last difference at r = 1.5), while p < 0.5 or p > 3 says the differences are not in the asymptotic range
(a small difference by chance, or a sign about to change), and the estimate would then shrink the band on
an accident.

Validation: with four or more levels the estimate is made from the finest three, and it is *validated* only
when the estimate from the coarser three (which did not use the finest level) has the finest level inside its
band: |φ₄ − φ₃| <= GCI_fine of (φ₁, φ₂, φ₃). A pure power-law sequence always passes (|φ₄ − φ₃| =
|ε₃₂|/r^p < 1.25|ε₃₂|/(r^p − 1)); a finest level that moves more than the coarser three predict fails, and the
point then gets Fs = 3 at the formal order. With exactly three levels nothing can validate the estimate: it
is reported as not validated.
"""
import math

FS_THREE, FS_OTHER = 1.25, 3.0
FORMAL_ORDER = 1.0
PLAUSIBLE = (0.5, 3.0)
LADDER_TOLERANCE = 0.05     # neighbour ratios within 5 % of each other: a √2 ladder of whole FFT-friendly sizes
                            # (128/180/256: 1.406, 1.422) is one; Celik's q(p) term takes the unequal ratios


def observed_order(phi, n):
    """Celik's observed order of three levels (coarse to fine: grid sizes n, means phi) and the sign s of
    ε₃₂/ε₂₁: p = |ln|ε₂₁/ε₃₂| + q(p)| / ln r₃₂ with q(p) = ln((r₃₂^p − s)/(r₂₁^p − s)) (here r₃₂ = n₃/n₂ is the
    finer pair's ratio), by fixed-point iteration from q = 0; q = 0 at a constant ratio."""
    (a, b, c), (n1, n2, n3) = phi, n
    e21, e32 = b - a, c - b
    if e21 == 0 or e32 == 0:
        return math.nan, 0.0
    s = math.copysign(1.0, e21 * e32)
    r_fine, r_coarse = n3 / n2, n2 / n1
    p, q = 1.0, 0.0
    for _ in range(100):
        p_new = abs(math.log(abs(e21 / e32)) + q) / math.log(r_fine)
        if abs(p_new - p) < 1e-12:
            break
        p = p_new
        try:
            q = math.log((r_fine**p - s) / (r_coarse**p - s))
        except (ValueError, ZeroDivisionError, OverflowError):
            return math.nan, s
    return p_new, s


def _fs3(phi, n):
    """(p, Fs, band, extrapolated, monotone, plausible) of the last three levels (coarse to fine)."""
    a, b, c = phi[-3:]
    r = n[-1] / n[-2]
    p, s = observed_order(phi[-3:], n[-3:])
    monotone = s > 0
    plausible = math.isfinite(p) and PLAUSIBLE[0] <= p <= PLAUSIBLE[1] and abs(c - b) < abs(b - a)
    if monotone and plausible:
        rp = r**p
        return p, FS_THREE, FS_THREE * abs(c - b) / (rp - 1), (rp * c - b) / (rp - 1), monotone, plausible
    return p, FS_OTHER, _formal_band(b, c, r), math.nan, monotone, plausible


def _formal_band(b, c, r):
    return FS_OTHER * abs(c - b) / (r**FORMAL_ORDER - 1)


def gci(ns, means):
    """The grid-convergence estimate of one point from its levels (grid sizes `ns`, their means). Returns a
    dict: value (the finest level), band (GCI_fine, absolute), fs, order (observed; NaN with two levels),
    extrapolated (NaN unless Fs = 1.25), levels_used (how many levels the band comes from), monotone,
    plausible, validated (True / False; None when there was no unused level to check against), check_band
    and check_gap (the coarser three's band and |φ₄ − φ₃|; NaN without a fourth level), checks (a short text
    naming each check and its outcome)."""
    pairs = sorted(zip((float(n) for n in ns), (float(m) for m in means)))
    if len(pairs) < 2:
        raise ValueError("a grid-convergence estimate needs at least two levels")
    n = [p[0] for p in pairs]
    phi = [p[1] for p in pairs]
    ratios = [b / a for a, b in zip(n, n[1:])]
    if min(ratios) <= 1 or max(ratios) / min(ratios) > 1 + LADDER_TOLERANCE:
        raise ValueError(f"levels {[int(x) for x in n]} are not a geometric ladder")
    r = ratios[-1]
    out = {"value": phi[-1], "order": math.nan, "extrapolated": math.nan, "monotone": None, "plausible": None,
           "validated": None, "check_band": math.nan, "check_gap": math.nan, "ratio": r}
    if len(phi) == 2:
        out.update(band=_formal_band(phi[0], phi[1], r), fs=FS_OTHER, levels_used=2,
                   checks=f"two levels: Fs {FS_OTHER:g} at the formal order {FORMAL_ORDER:g}")
        return out
    p, fs, band, ext, mono, plaus = _fs3(phi, n)
    out.update(order=p, fs=fs, band=band, extrapolated=ext, monotone=mono, plausible=plaus, levels_used=3)
    checks = ["monotone" if mono else "oscillatory",
              f"p = {p:.2f} " + ("plausible" if plaus else f"outside [{PLAUSIBLE[0]:g}, {PLAUSIBLE[1]:g}]")]
    if len(phi) >= 4:
        _, fs_c, band_c, _, _, _ = _fs3(phi[:-1], n[:-1])
        gap = abs(phi[-1] - phi[-2])
        ok = fs_c == FS_THREE and gap <= band_c
        out.update(check_band=band_c, check_gap=gap, validated=ok)
        coarse = "/".join(str(int(x)) for x in n[-4:-1])
        if fs_c != FS_THREE:
            checks.append(f"N = {coarse} not in the asymptotic range: nothing validates N = {int(n[-1])}")
        else:
            checks.append(f"N = {int(n[-1])} {'inside' if ok else 'outside'} the band of N = {coarse} "
                          f"({gap:.3g} {'<=' if ok else '>'} {band_c:.3g})")
        if not ok and fs == FS_THREE:
            out.update(fs=FS_OTHER, band=_formal_band(phi[-2], phi[-1], r), extrapolated=math.nan)
    else:
        checks.append("not validated (no level left to check against)")
    checks.append(f"Fs {out['fs']:g}")
    out["checks"] = "; ".join(checks)
    return out
