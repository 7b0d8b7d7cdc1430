"""FitzHugh-Nagumo cable (excitable form) with implicit diffusion, and the muscle driver k = k_m·max(v, 0)⁴.

    ∂v/∂t = D v_ss + v(1 − v)(v − v_a) − w + I(s, t),   ∂w/∂t = ε(v − γw),   v_s = 0 at both ends
    (no-flux, the default) or v = 0 at both ends (`ends='dirichlet'`: held at the end faces, ghost cell −v;
`ends='held_node'`: held at a node one spacing outside each end, ghost cell 0).

Cell-centred finite volumes on its own uniform grid; IMEX Euler: reaction explicit, diffusion backward Euler
(a constant tridiagonal matrix factorised once, Thomas sweeps per step): unconditionally stable in D·Δt/dx².
Time is in FHN units; the coupling advances it by dt_f = dt·F/T per fluid step (paper eq. FHN_dt)."""
import math

import numpy as np
from numba import njit


class FHNParams:
    """Excitable-medium parameters (FHN units)."""

    def __init__(self, D, v_a=0.1, epsilon=0.01, gamma=0.5, stimulus=0.5, stimulus_duration=5.0):
        self.D, self.v_a, self.epsilon, self.gamma = float(D), float(v_a), float(epsilon), float(gamma)
        self.stimulus, self.stimulus_duration = float(stimulus), float(stimulus_duration)


def auto_dx(D, dx_max=1.0):
    """Cable spacing resolving the front width √(2D) with 5 cells (Nagumo speed error < 0.5 %)."""
    return min(dx_max, math.sqrt(2.0 * D) / 5.0)


ENDS = ("no_flux", "dirichlet", "held_node")
END_FACTOR = {"no_flux": 1.0, "dirichlet": 3.0, "held_node": 2.0}


def end_coefficient(r, ends):
    """The end cells' diagonal term of −r·L: r with no flux (v_s = 0), 3r with v = 0 held at the end faces
    (ghost cell v_ghost = −v_end: the face value (v_end + v_ghost)/2 is 0), 2r with v = 0 held at a node one
    spacing outside each end (ghost v = 0: the C code's held nodes)."""
    if ends not in ENDS:
        raise ValueError(f"cable ends {ends!r}: choose one of {ENDS}")
    return END_FACTOR[ends] * r


@njit(cache=True)
def factorise(n, r, e):
    """Thomas factorisation of (I − r·L), L the second difference with end diagonal e (r: no flux; 3r:
    v = 0 at the end faces): returns (c', 1/denominators)."""
    cp = np.empty(n)
    inv = np.empty(n)
    if n == 1:
        cp[0] = 0.0
        inv[0] = 1.0
        return cp, inv
    b0 = 1.0 + e
    inv[0] = 1.0 / b0
    cp[0] = -r * inv[0]
    for i in range(1, n):
        b = 1.0 + (e if i == n - 1 else 2.0 * r)
        den = b + r * cp[i - 1]
        inv[i] = 1.0 / den
        cp[i] = -r * inv[i]
    return cp, inv


@njit(cache=True, fastmath=True)
def fhn_step(v, w, stim, amp, dt, va, eps, gamma, r, cp, inv, work):
    """One IMEX step in place: explicit reaction into `work`, then the tridiagonal solve into v."""
    n = v.shape[0]
    for i in range(n):
        vi = v[i]
        wi = w[i]
        work[i] = vi + dt * (vi * (1.0 - vi) * (vi - va) - wi + amp * stim[i])
        w[i] = wi + dt * eps * (vi - gamma * wi)
    # forward sweep: d'_i = (d_i + r d'_{i-1}) / den_i   (sub-diagonal is −r)
    work[0] = work[0] * inv[0]
    for i in range(1, n):
        work[i] = (work[i] + r * work[i - 1]) * inv[i]
    v[n - 1] = work[n - 1]
    for i in range(n - 2, -1, -1):
        v[i] = work[i] - cp[i] * v[i + 1]


class Cable:
    """v, w on `nodes` cells over [0, length] (FHN length units). `pacemaker` = (s0, s1) in cable fractions.
    The stimulus is on for `stimulus_duration` FHN time units at the start of each beat of `beat` units.
    `ends`: 'no_flux' (v_s = 0), 'dirichlet' (v = 0 at s = 0 and s = length) or 'held_node' (v = 0 at
    s = −dx/2 and length + dx/2, one node spacing outside the end cells)."""

    def __init__(self, params, length, nodes, pacemaker, dt, beat=128.0, ends="no_flux"):
        self.p, self.length, self.n, self.dt, self.beat = params, float(length), int(nodes), float(dt), float(beat)
        end_coefficient(0.0, ends)
        self.ends = ends
        self.dx = self.length / self.n
        self.s = (np.arange(self.n) + 0.5) * self.dx
        self.v = np.zeros(self.n)
        self.w = np.zeros(self.n)
        self._work = np.zeros(self.n)
        a, b = pacemaker
        self.stim_mask = ((self.s >= a * self.length) & (self.s <= b * self.length)).astype(float)
        if self.stim_mask.sum() == 0:
            self.stim_mask[int(min(self.n - 1, 0.5 * (a + b) * self.n))] = 1.0
        self.t = 0.0
        self.steps = 0
        self.set_dt(dt)

    def set_dt(self, dt):
        """(Re)factorise the implicit diffusion matrix for step dt (FHN time units). The clock goes on from
        the current time: t = t_base + (steps − steps_base)·dt with the base set here (exact multiples of dt
        within a segment of constant dt, no drift; a run that sets dt once before stepping has t = steps·dt)."""
        self.dt = float(dt)
        self.r = self.p.D * self.dt / self.dx**2
        self._cp, self._inv = factorise(self.n, self.r, end_coefficient(self.r, self.ends))
        self.t_base, self.steps_base = self.t, self.steps

    def set_ends(self, ends):
        """Switch the boundary condition (ENDS) and refactorise at the current dt (the
        clock is not touched)."""
        self.ends = ends
        self._cp, self._inv = factorise(self.n, self.r, end_coefficient(self.r, ends))

    def stimulus_on(self, t):
        return (t % self.beat) < self.p.stimulus_duration

    def step(self, t=None):
        """Advance one dt (the stimulus is evaluated at the cable's own time unless `t` is given)."""
        tt = self.t if t is None else t
        amp = self.p.stimulus if self.stimulus_on(tt) else 0.0
        fhn_step(self.v, self.w, self.stim_mask, amp, self.dt, self.p.v_a, self.p.epsilon, self.p.gamma,
                 self.r, self._cp, self._inv, self._work)
        self.steps += 1
        self.t = self.t_base + (self.steps - self.steps_base) * self.dt

    def front(self, threshold=0.3):
        """(leftmost, rightmost) position where v crosses `threshold` (linear interpolation between cells),
        NaN when nothing is active."""
        v, s, dx = self.v, self.s, self.dx
        on = np.nonzero(v > threshold)[0]
        if on.size == 0:
            return math.nan, math.nan
        i, j = on[0], on[-1]
        left = s[i] - (v[i] - threshold) / (v[i] - v[i - 1]) * dx if i > 0 else s[i]
        right = s[j] + (v[j] - threshold) / (v[j] - v[j + 1]) * dx if j < self.n - 1 else s[j]
        return left, right

    def state(self):
        return {"v": self.v.copy(), "w": self.w.copy(), "t": self.t, "steps": self.steps,
                "t_base": self.t_base, "steps_base": self.steps_base}

    def load_state(self, s):
        """Restore v, w and the clock (time, steps and the base of the current dt segment; a state without a
        base, from before the base was kept, starts a segment at its time)."""
        self.v[...] = s["v"]
        self.w[...] = s["w"]
        self.steps = int(s["steps"])
        self.t = float(s["t"])
        self.t_base = float(s.get("t_base", self.t))
        self.steps_base = int(s.get("steps_base", self.steps))


def peak_potential(p):
    """Upper bound of v: the largest root of v(1 − v)(v − v_a) + I = 0 (the stimulated reaction's fixed point,
    w ≥ 0 only lowers it; 1.315 for the defaults, against ≈ 1.30 measured at the pacemaker)."""
    roots = np.roots([-1.0, 1.0 + p.v_a, -p.v_a, max(p.stimulus, 0.0)])
    return float(max(1.0, max(r.real for r in roots if abs(r.imag) < 1e-9)))


def muscle_stiffness(v, k_m, out=None):
    """k_e = k_m·max(v, 0)⁴ (paper eq. FHN_muscle_spring, negative potentials clipped)."""
    vp = np.maximum(v, 0.0, out=out)
    vp *= vp
    vp *= vp
    vp *= k_m
    return vp


def stretch_weights(station_s, cable):
    """Conservative cable -> muscle transfer (CSR arrays ptr, idx, w): station k represents the stretch between
    the midpoints to its neighbours; w = |stretch ∩ cell| / |stretch| over the cable's cells (none outside the
    cable, where v = 0), so Σ_k |stretch_k|·a_k = ∫ max(v, 0)⁴ ds over the stretches, whatever the spacings."""
    s = np.asarray(station_s, float)
    mid = 0.5 * (s[1:] + s[:-1])
    lo = np.concatenate([[2 * s[0] - mid[0]], mid])
    hi = np.concatenate([mid, [2 * s[-1] - mid[-1]]])
    ptr, idx, w = [0], [], []
    for a, b in zip(lo, hi):
        for j in range(max(0, int(a // cable.dx)), min(cable.n, int(b // cable.dx) + 1)):
            overlap = min(b, (j + 1) * cable.dx) - max(a, j * cable.dx)
            if overlap > 0:
                idx.append(j)
                w.append(overlap / (b - a))
        ptr.append(len(idx))
    return np.array(ptr, np.int64), np.array(idx, np.int64), np.array(w, float)


@njit(cache=True, fastmath=True)
def averaged_stiffness(v, ptr, idx, w, k_m, out):
    """out[k] = k_m · Σ w max(v, 0)⁴ over station k's stretch of cable."""
    for k in range(out.shape[0]):
        acc = 0.0
        for p in range(ptr[k], ptr[k + 1]):
            x = v[idx[p]]
            if x > 0.0:
                x2 = x * x
                acc += w[p] * x2 * x2
        out[k] = k_m * acc


@njit(cache=True)
def accumulate(k, active, dt, impulse, peak):
    """In place, per station: k *= active (when given), impulse += k·Δt, peak = max(peak, k)."""
    for i in range(k.shape[0]):
        if active.shape[0]:
            k[i] *= active[i]
        impulse[i] += k[i] * dt
        if k[i] > peak[i]:
            peak[i] = k[i]


ACTIVATIONS = ("point", "average")


class MuscleDriver:
    """Driver (called by IBModel before the forces each step): one cable step per fluid step with
    dt_f = dt·F/T, then springs.stiffness = k_m·a with a = max(v,0)⁴ of v interpolated (linearly) to the muscle
    stations (`activation='point'`) or the cable average of max(v,0)⁴ over each station's stretch ('average',
    converges with the grid). `active` (0/1 per station; none: all) switches muscles off. `impulse_station`
    accumulates k_e,k·Δt per station (the muscle impulse), `peak_stiffness` the largest k_e,k so far."""

    def __init__(self, cable, springs, station_s, k_m, period, activation="average", active=None):
        if activation not in ACTIVATIONS:
            raise ValueError(f"muscle activation {activation!r}: choose one of {ACTIVATIONS}")
        self.cable, self.springs, self.k_m, self.period = cable, springs, float(k_m), float(period)
        self.activation = activation
        self.active = np.zeros(0) if active is None else np.asarray(active, float)
        self._csr = stretch_weights(station_s, cable)
        s = np.clip(np.asarray(station_s, float), cable.s[0], cable.s[-1])
        self.inside = (np.asarray(station_s) >= 0) & (np.asarray(station_s) <= cable.length)
        j = np.clip(np.searchsorted(cable.s, s) - 1, 0, cable.n - 2)
        self._j, self._j1 = j, j + 1
        self._a = (s - cable.s[j]) / cable.dx
        self._v = np.zeros(len(s))
        self.impulse_station = np.zeros(len(s))
        self.peak_stiffness = np.zeros(len(s))
        self.springs.max_stiffness[...] = self.k_m * peak_potential(cable.p) ** 4   # for the dt estimate

    @property
    def impulse(self):
        return float(self.impulse_station.sum())

    def set_dt(self, dt):
        self.cable.set_dt(dt * self.cable.beat / self.period)

    def station_v(self):
        c = self.cable
        np.multiply(c.v[self._j], 1.0 - self._a, out=self._v)
        self._v += c.v[self._j1] * self._a
        self._v *= self.inside
        return self._v

    def finite(self):
        """The cable potential is finite (the model's guard; the stiffness transfer skips NaN: NaN > 0 is
        false, so a NaN cable would otherwise just switch the muscles off)."""
        return bool(np.all(np.isfinite(self.cable.v)))

    def __call__(self, model, t, dt):
        self.cable.step()
        k = self.springs.stiffness
        if self.activation == "average":
            averaged_stiffness(self.cable.v, *self._csr, self.k_m, k)
        else:
            muscle_stiffness(self.station_v(), self.k_m, out=k)
        accumulate(k, self.active, dt, self.impulse_station, self.peak_stiffness)

    def state(self):
        return {**self.cable.state(), "impulse": self.impulse_station.copy(), "peak": self.peak_stiffness.copy()}

    def load_state(self, s):
        self.cable.load_state(s)
        self.impulse_station[...] = s.get("impulse", 0.0)
        self.peak_stiffness[...] = s.get("peak", 0.0)
