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


def _forget_wisdom():
    global _wisdom_loaded
    pyfftw.forget_wisdom()
    _wisdom_loaded = False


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
# grid.precision -> (real, complex) dtype of the Eulerian state (velocity, spectral velocity, grid forces, AB
# history, FFT plans); the Lagrangian state, forces, FHN, the dt estimate and every reduction stay float64
PRECISIONS = {"float64": (np.float64, np.complex128), "float32": (np.float32, np.complex64)}


# grid.fft_planner -> FFTW planner flag. FFTW_MEASURE times candidate algorithms and keeps the fastest, so two
# processes (or one machine under different load) can pick different algorithms, whose round-off differs: a
# run is then not bitwise reproducible, and at the flows that amplify round-off its numbers change (measured:
# solver/README.md). FFTW_ESTIMATE picks by a fixed cost model: the same plan in every process of a machine.
PLANNERS = {"estimate": "FFTW_ESTIMATE", "measure": "FFTW_MEASURE"}


FFT_PRIMES = (2, 3, 5, 7)


def fft_friendly(m):
    """True when the cell count m has no prime factor above 7 (fast FFTW plans)."""
    m = int(m)
    if m < 1:
        return False
    for p in FFT_PRIMES:
        while m % p == 0:
            m //= p
    return m == 1


def y_cells(n, length, height, tol=1e-9):
    """(ny, exact): the y cell count of a box of `height` at h = length/n, and whether height/h is a whole
    number within `tol` relative."""
    r = float(height) * n / float(length)
    ny = int(round(r))
    return ny, ny >= 1 and abs(r - ny) <= tol * r


def nearest_fft_heights(n, length, height):
    """(below, above): the FFT-friendly box heights ny·h (h = length/n, ny with prime factors 2, 3, 5, 7 only)
    nearest to `height` from below (None if there is none) and above (≥ height)."""
    h = float(length) / n
    r = float(height) / h
    lo = int(np.floor(r + 1e-9 * r))
    hi = max(lo, 1)
    while hi < r * (1 - 1e-9) or not fft_friendly(hi):
        hi += 1
    while lo >= 1 and not fft_friendly(lo):
        lo -= 1
    return (lo * h if lo >= 1 else None), hi * h


class Grid:
    """Periodic grid of nx × ny cells of side h = length/n: nx = n cells in x (side length_x = `length`), ny =
    height/h cells in y (side length_y = `height`; None: the square box, ny = n). Arrays are (ny, nx), row j = y,
    column i = x; the r2c half-plane is (ny, nx//2 + 1). Nodes at (x_i, y_j) = (i·h, j·h). Layout 'collocated':
    u, v, p at the nodes; 'staggered' (MAC): p at the nodes, u at ((i+½)h, jh), v at (ih, (j+½)h).
    `offsets[c]` = (x, y) offset in units of h of velocity component c. `n` and `length` are the x values."""

    def __init__(self, n, length=1.0, layout="staggered", threads=1, height=None, precision="float64",
                 planner="estimate"):
        if layout not in LAYOUTS:
            raise ValueError(f"unknown grid layout {layout!r}; choose one of {LAYOUTS}")
        if precision not in PRECISIONS:
            raise ValueError(f"unknown grid precision {precision!r}; choose one of {', '.join(PRECISIONS)}")
        if planner not in PLANNERS:
            raise ValueError(f"unknown FFTW planner {planner!r}; choose one of {', '.join(PLANNERS)}")
        self.precision, self.planner = precision, planner
        self.real_dtype, self.complex_dtype = PRECISIONS[precision]
        self.layout, self.staggered = layout, layout == "staggered"
        self.threads = int(threads)                # FFTW plans and numba grid loops
        self.offsets = np.array([[0.5, 0.0], [0.0, 0.5]]) if self.staggered else np.zeros((2, 2))
        self.n = self.nx = int(n)
        self.length = self.length_x = float(length)
        self.h = self.length / self.n
        if height is None:
            self.ny, self.length_y = self.nx, self.length
        else:
            ny, exact = y_cells(self.n, self.length, height)
            if not exact:
                raise ValueError(f"box height {height!r} is not a whole number of cells h = {self.h!r}")
            self.ny, self.length_y = ny, ny * self.h
        self.square = self.ny == self.nx
        self.x = np.arange(self.nx) * self.h
        self.y = np.arange(self.ny) * self.h
        nx, ny = self.nx, self.ny
        kx = np.arange(nx // 2 + 1)
        ky = np.fft.fftfreq(ny, 1.0 / ny)
        # 1D Fourier symbols on the r2c half-plane: D0 -> i·sin(2πk/N)/h, 1D second difference -> lx, ly
        self.sx = np.sin(2 * np.pi * kx / nx) / self.h
        self.sy = np.sin(2 * np.pi * ky / ny) / self.h
        self.lx = -(4.0 / self.h**2) * np.sin(np.pi * kx / nx) ** 2
        self.ly = -(4.0 / self.h**2) * np.sin(np.pi * ky / ny) ** 2
        # exact zeros where sin(2πk/N) vanishes (k = 0, N/2)
        self.sx[np.abs(self.sx) < 1e-12 / self.h] = 0.0
        self.sy[np.abs(self.sy) < 1e-12 / self.h] = 0.0
        if self.staggered:   # backward difference faces -> centres: (1 − e^{−iθ})/h
            self.ax = (1 - np.exp(-2j * np.pi * kx / nx)) / self.h
            self.ay = (1 - np.exp(-2j * np.pi * ky / ny)) / self.h
        else:                # centred D0: i·sin(θ)/h
            self.ax, self.ay = 1j * self.sx, 1j * self.sy
        self.ax, self.ay = np.ascontiguousarray(self.ax), np.ascontiguousarray(self.ay)

    def component_coords(self, c):
        """(x, y) 1D coordinates of the nodes of velocity component c."""
        return self.x + self.offsets[c, 0] * self.h, self.y + self.offsets[c, 1] * self.h

    @property
    def shape(self):
        return (self.ny, self.nx)

    @property
    def spectral_shape(self):
        return (self.ny, self.nx // 2 + 1)

    @property
    def cells(self):
        """nx·ny (the FFTs are unnormalised: the spectral update folds in 1/cells)."""
        return self.nx * self.ny

    def real_array(self, components=None, dtype=None):
        """Zeroed aligned grid array(s) in the grid's precision (or `dtype`)."""
        shape = self.shape if components is None else (components,) + self.shape
        a = pyfftw.empty_aligned(shape, dtype=dtype or self.real_dtype)
        a[...] = 0.0
        return a

    def spectral_array(self, components=None, dtype=None):
        """Zeroed aligned r2c half-plane array(s) in the grid's precision (or `dtype`)."""
        shape = self.spectral_shape if components is None else (components,) + self.spectral_shape
        a = pyfftw.empty_aligned(shape, dtype=dtype or self.complex_dtype)
        a[...] = 0.0
        return a


class FFTPlans:
    """r2c / c2r plans bound to fixed buffers. `forward(i)` transforms real[i] -> spec[i];
    `inverse(i, out)` transforms spec[i] -> out[i] (out is one of the registered targets); `forward_all()`,
    `inverse_all(out)` do every component: one plan per component on one thread (faster there), one
    batched plan on `threads` FFTW threads otherwise (2.0× on 2 cores at 512², against 1.7× for two
    single-thread plans side by side). Unnormalised (FFTW convention): the caller folds 1/(nx·ny) into its
    spectral update."""

    def __init__(self, grid, real, spec, targets, threads=1):
        flags = (PLANNERS[grid.planner],)
        if grid.planner == "estimate":
            # FFTW reuses wisdom of at least the requested rigour, so measured wisdom in this process (a measure
            # run built earlier) would leak into an estimate plan: forget it, and never load the cache
            _forget_wisdom()
        else:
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
        if grid.planner == "measure" and pyfftw.export_wisdom() != before:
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
