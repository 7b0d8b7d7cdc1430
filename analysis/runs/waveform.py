"""Measures of one U*(t) waveform: phase average, high-frequency power share, peak count, backflow share."""
import numpy as np
from scipy import signal


def phase_average(t, u, phases, period=1.0):
    """Mean of u in `phases` equal bins of beat phase (empty bins interpolated)."""
    k = np.minimum(((t / period) % 1.0 * phases).astype(int), phases - 1)
    s, c = np.bincount(k, u, phases), np.bincount(k, minlength=phases)
    w = np.where(c > 0, s / np.maximum(c, 1), np.nan)
    good = np.isfinite(w)
    x = np.arange(phases)
    return np.interp(x, x[good], w[good], period=phases) if good.any() else w


def hf_power_fraction(u, t, harmonic, period=1.0):
    """Share of the power of u − mean(u) at frequencies above `harmonic` × the beat frequency (uniform samples)."""
    if len(u) < 8:
        return np.nan
    P = np.abs(np.fft.rfft(u - u.mean())) ** 2
    f = np.fft.rfftfreq(len(u), d=(t[-1] - t[0]) / (len(t) - 1)) * period
    total = P[1:].sum()
    return float(P[f > harmonic + 1e-9].sum() / total) if total > 0 else 0.0


def count_peaks(w, prominence=0.1):
    """Peaks of the periodic waveform w that are positive and whose topographic prominence is >= prominence ×
    (max − min) (scipy.signal.find_peaks on one period started at the global minimum, so no peak straddles
    the ends)."""
    w = np.asarray(w, float)
    if not np.isfinite(w).all():
        return np.nan
    if w.max() <= 0:
        return 0
    w = np.roll(w, -int(np.argmin(w)))
    w = np.append(w, w[0])
    peaks, _ = signal.find_peaks(w, prominence=prominence * (w.max() - w.min()))
    return int(np.count_nonzero(w[peaks] > 0))


def backflow_fraction(u):
    """∫ max(−u, 0) / ∫ |u| (uniform samples); NaN without flow."""
    a = np.abs(u).sum()
    return float(np.clip(-u, 0, None).sum() / a) if a > 0 else np.nan
