"""Periodic uniform grid, discrete Fourier symbols and pyFFTW plans (built once)."""
import os
import pickle

import numpy as np
import pyfftw

WISDOM = os.environ.get("HEARTPUMP_FFTW_WISDOM",
                        os.path.join(os.path.expanduser("~"), ".cache", "heartpump", "fftw_wisdom.pkl"))
_wisdom_loaded = False


def _load_wisdom():
    """FFTW wisdom cached per machine: plans (and hence round-off) are identical from run to run."""
    global _wisdom_loaded
    if not _wisdom_loaded and os.path.exists(WISDOM):
        try:
            with open(WISDOM, "rb") as fh:
                pyfftw.import_wisdom(pickle.load(fh))
        except (OSError, pickle.PickleError, EOFError, ValueError, TypeError):
            pass
    _wisdom_loaded = True


def _save_wisdom():
    try:
        os.makedirs(os.path.dirname(WISDOM), exist_ok=True)
        tmp = f"{WISDOM}.tmp-{os.getpid()}"
        with open(tmp, "wb") as fh:
            pickle.dump(pyfftw.export_wisdom(), fh)
        os.replace(tmp, WISDOM)
    except OSError:
        pass


LAYOUTS = ("staggered", "collocated")


class Grid:
    """N×N periodic grid of side `length`; nodes at x_i = i·h. Layout 'collocated': u, v, p at the nodes;
    'staggered' (MAC): p at the nodes, u at ((i+½)h, jh), v at (ih, (j+½)h).
    `offsets[c]` = (x, y) offset in units of h of velocity component c."""

    def __init__(self, n, length=1.0, layout="staggered", threads=1):
        if layout not in LAYOUTS:
            raise ValueError(f"unknown grid layout {layout!r}; choose one of {LAYOUTS}")
        self.layout, self.staggered = layout, layout == "staggered"
        self.threads = int(threads)                # FFTW plans and numba grid loops
        self.offsets = np.array([[0.5, 0.0], [0.0, 0.5]]) if self.staggered else np.zeros((2, 2))
        self.n = int(n)
        self.length = float(length)
        self.h = self.length / self.n
        self.x = np.arange(self.n) * self.h
        kx = np.arange(self.n // 2 + 1)
        ky = np.fft.fftfreq(self.n, 1.0 / self.n)
        # 1D Fourier symbols on the r2c half-plane: D0 -> i·sin(2πk/N)/h, 1D second difference -> lx, ly
        self.sx = np.sin(2 * np.pi * kx / self.n) / self.h
        self.sy = np.sin(2 * np.pi * ky / self.n) / self.h
        self.lx = -(4.0 / self.h**2) * np.sin(np.pi * kx / self.n) ** 2
        self.ly = -(4.0 / self.h**2) * np.sin(np.pi * ky / self.n) ** 2
        # exact zeros where sin(2πk/N) vanishes (k = 0, N/2)
        self.sx[np.abs(self.sx) < 1e-12 / self.h] = 0.0
        self.sy[np.abs(self.sy) < 1e-12 / self.h] = 0.0
        if self.staggered:   # backward difference faces -> centres: (1 − e^{−iθ})/h
            self.ax = (1 - np.exp(-2j * np.pi * kx / self.n)) / self.h
            self.ay = (1 - np.exp(-2j * np.pi * ky / self.n)) / self.h
        else:                # centred D0: i·sin(θ)/h
            self.ax, self.ay = 1j * self.sx, 1j * self.sy
        self.ax, self.ay = np.ascontiguousarray(self.ax), np.ascontiguousarray(self.ay)

    def component_coords(self, c):
        """(x, y) 1D coordinates of the nodes of velocity component c."""
        return self.x + self.offsets[c, 0] * self.h, self.x + self.offsets[c, 1] * self.h

    @property
    def shape(self):
        return (self.n, self.n)

    @property
    def spectral_shape(self):
        return (self.n, self.n // 2 + 1)

    def real_array(self, components=None):
        shape = self.shape if components is None else (components,) + self.shape
        a = pyfftw.empty_aligned(shape, dtype="float64")
        a[...] = 0.0
        return a

    def spectral_array(self, components=None):
        shape = self.spectral_shape if components is None else (components,) + self.spectral_shape
        a = pyfftw.empty_aligned(shape, dtype="complex128")
        a[...] = 0.0
        return a


class FFTPlans:
    """r2c / c2r plans bound to fixed buffers. `forward(i)` transforms real[i] -> spec[i];
    `inverse(i, out)` transforms spec[i] -> out[i] (out is one of the registered targets); `forward_all()`,
    `inverse_all(out)` do every component: one plan per component on one thread (faster there), one
    batched plan on `threads` FFTW threads otherwise (2.0× on 2 cores at 512², against 1.7× for two
    single-thread plans side by side). Unnormalised (FFTW convention): the caller folds 1/N^2 into its
    spectral update."""

    def __init__(self, grid, real, spec, targets, flags=("FFTW_MEASURE",), threads=1):
        _load_wisdom()
        before = pyfftw.export_wisdom()
        self.grid = grid
        self.real, self.spec = real, spec
        self._fwd = [pyfftw.FFTW(real[i], spec[i], axes=(0, 1), direction="FFTW_FORWARD",
                                 flags=flags, threads=threads) for i in range(real.shape[0])]
        self._inv = {}
        for name, out in targets.items():
            self._inv[name] = [pyfftw.FFTW(spec[i], out[i], axes=(0, 1), direction="FFTW_BACKWARD",
                                           flags=flags + ("FFTW_DESTROY_INPUT",), threads=threads)
                               for i in range(out.shape[0])]
        self._fwd_all = self._inv_all = None
        if threads > 1:
            self._fwd_all = pyfftw.FFTW(real, spec, axes=(1, 2), direction="FFTW_FORWARD", flags=flags,
                                        threads=threads)
            self._inv_all = {name: pyfftw.FFTW(spec, out, axes=(1, 2), direction="FFTW_BACKWARD",
                                               flags=flags + ("FFTW_DESTROY_INPUT",), threads=threads)
                             for name, out in targets.items()}
        if pyfftw.export_wisdom() != before:
            _save_wisdom()
        self.count = 0

    def forward(self, i):
        self._fwd[i].execute()
        self.count += 1

    def inverse(self, name, i):
        self._inv[name][i].execute()
        self.count += 1

    def forward_all(self):
        if self._fwd_all is None:
            for i in range(len(self._fwd)):
                self.forward(i)
            return
        self._fwd_all.execute()
        self.count += len(self._fwd)

    def inverse_all(self, name):
        if self._inv_all is None:
            for i in range(len(self._inv[name])):
                self.inverse(name, i)
            return
        self._inv_all[name].execute()
        self.count += len(self._inv[name])
