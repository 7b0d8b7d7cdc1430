"""Models: state + `step(Δt)`. FluidModel (no structure), IBModel (fluid + immersed structure)."""
import numpy as np

from . import delta
from .fluid import Fluid
from .forces import ForceSet
from .grid import Grid, y_cells
from .dt_estimate import structural_dt
from .timestep import check_state


class FluidModel:
    """Navier-Stokes alone: no structure, no spreading, no force array."""

    def __init__(self, grid, rho, mu, store_pressure=False, scheme="ab3", mean_mode="free"):
        self.grid = grid
        self.fluid = Fluid(grid, rho, mu, store_pressure, scheme, mean_mode)
        self.t, self.steps, self.dt = 0.0, 0, 0.0

    def step(self, dt):
        self.fluid.step(dt)
        self.t += dt
        self.steps += 1

    @property
    def max_u(self):
        return self.fluid.max_u

    @property
    def box_mean_velocity(self):
        """Box average of uⁿ (2-vector): the k = 0 Fourier mode, O(1) (fluid.mean_mode)."""
        return self.fluid.box_mean_velocity

    def finite(self):
        """max |u| of the last step finite (it is NaN when u holds a NaN or an Inf) and the k = 0 mode of û
        finite (every entry of uⁿ⁺¹ enters it)."""
        return bool(np.isfinite(self.fluid.max_u) and np.all(np.isfinite(self.fluid.uh[:, 0, 0])))

    def guard(self, dt, binding, u_runaway=None):
        """Raise timestep.BlowUp on NaN/Inf, CFL > 1 or runaway |u|; return the step's CFL number."""
        h, mu = self.grid.h, self.max_u
        cfl = mu * dt / h if np.isfinite(mu) else np.inf
        full = self.steps % 10 == 0 or not np.isfinite(cfl) or cfl > 1
        check_state(self.steps, self.t, mu, dt, h, binding, self.finite() if full else True,
                    u_runaway if u_runaway else 2.0 * h / dt)
        return cfl

    def dt_limits(self):
        return {}

    def state(self):
        return {"uh": self.fluid.uh.copy(), "u": self.fluid.u.copy(), "t": self.t, "steps": self.steps,
                **{f"fluid_{k}": v for k, v in self.fluid.history().items()}}

    def load_state(self, s):
        self.fluid.uh[...] = s["uh"]
        self.fluid.u[...] = s["u"]
        self.fluid.load_history({k[len("fluid_"):]: v for k, v in s.items() if k.startswith("fluid_")})
        self.t, self.steps = float(s["t"]), int(s["steps"])


class IBModel(FluidModel):
    """Immersed boundary on the periodic fluid (Peskin 2002 §7):
    X½ = Xⁿ + Δt/2·J(Xⁿ)uⁿ;  f½ = S(X½)F(X½);  uⁿ⁺¹ from the fluid step (scheme: ab3, ab2 or midpoint);
    Xⁿ⁺¹ = Xⁿ + Δt·J(X½)u½ (u½: the fluid step's structure velocity). `drivers` (e.g. the FHN muscles) run
    before the forces each step. scheme euler: the first-order step of the Ciona C code (`_step_euler`)."""

    def __init__(self, grid, rho, mu, structure, forces, kernel="cosine", drivers=(), store_pressure=False,
                 scheme="ab3", mean_mode="free"):
        super().__init__(grid, rho, mu, store_pressure, scheme, mean_mode)
        self.structure, self.forces, self.drivers = structure, list(forces), list(drivers)
        self.kid = delta.kernel_id(kernel)
        nb = structure.nb
        self.X = structure.X                       # live positions (shared with the structure)
        self.X_half = self.X.copy()
        self.U = np.zeros((nb, 2))
        self.F = np.zeros((nb, 2))
        self.f = grid.real_array(2)                # f½; zero between steps (the fluid step consumes it)
        self.force_set = ForceSet(self.forces, nb)

    def compute_forces(self, X, t):
        self.F[...] = 0.0
        self.force_set.add(X, t, self.F)
        return self.F

    def step(self, dt):
        if self.fluid.scheme == "euler":
            self._step_euler(dt)
            return
        g, fl, h = self.grid, self.fluid, self.grid.h
        delta.interpolate(fl.u[0], fl.u[1], self.X, self.U, self.kid, h, g.offsets)
        np.multiply(self.U, 0.5 * dt, out=self.X_half)
        self.X_half += self.X
        t_half = self.t + 0.5 * dt
        for d in self.drivers:
            d(self, t_half, dt)
        self.compute_forces(self.X_half, t_half)
        delta.spread(self.X_half, self.F, self.f[0], self.f[1], h, self.kid, g.offsets)
        fl.step(dt, self.f)
        delta.interpolate(fl.u_half[0], fl.u_half[1], self.X_half, self.U, self.kid, h, g.offsets)
        self.U *= dt
        self.X += self.U
        self.t += dt
        self.steps += 1

    def _step_euler(self, dt):
        """First order (the Ciona C code's): fⁿ = S(Xⁿ)F(Xⁿ); uⁿ⁺¹ from the first-order fluid step;
        Xⁿ⁺¹ = Xⁿ + Δt·J(Xⁿ)uⁿ⁺¹."""
        g, fl, h = self.grid, self.fluid, self.grid.h
        for d in self.drivers:
            d(self, self.t, dt)
        self.compute_forces(self.X, self.t)
        delta.spread(self.X, self.F, self.f[0], self.f[1], h, self.kid, g.offsets)
        fl.step(dt, self.f)
        delta.interpolate(fl.u[0], fl.u[1], self.X, self.U, self.kid, h, g.offsets)
        self.U *= dt
        self.X += self.U
        self.t += dt
        self.steps += 1

    def set_dt(self, dt):
        self.dt = dt
        for d in self.drivers:
            if hasattr(d, "set_dt"):
                d.set_dt(dt)

    @property
    def net_force(self):
        """ΣF over the Lagrangian points of the last step's forces (2-vector): the k = 0 mode of the spread
        force times the cell area, Σ_x f h² (the delta kernels sum to one). With fluid.mean_mode free the box
        mean velocity grows by ΣF Δt/(ρ Lx Ly) per step; with zero it is removed from the fluid."""
        return self.F.sum(axis=0)

    def finite(self):
        return bool(super().finite() and np.all(np.isfinite(self.X)) and
                    all(d.finite() for d in self.drivers if hasattr(d, "finite")))

    def dt_limits(self):
        return structural_dt(self)

    def state(self):
        s = super().state()
        s.update(X=self.X.copy())
        for k, d in enumerate(self.drivers):
            if hasattr(d, "state"):
                for key, val in d.state().items():
                    s[f"driver{k}_{key}"] = val
        return s

    def load_state(self, s):
        super().load_state(s)
        self.X[...] = s["X"]
        for k, d in enumerate(self.drivers):
            if hasattr(d, "load_state"):
                pre = f"driver{k}_"
                d.load_state({key[len(pre):]: v for key, v in s.items() if key.startswith(pre)})


def box_height(g):
    """grid.height of a grid config section: None for the square box (auto)."""
    h = g.get("height", "auto")
    return None if h == "auto" else float(h)


def box_lengths(cfg):
    """(Lx, Ly) of the periodic box, as the Grid built from cfg has them (Ly = ny·h for an explicit height)."""
    g = cfg["grid"]
    height = box_height(g)
    if height is None:
        return float(g["length"]), float(g["length"])
    ny, _ = y_cells(g["n"], g["length"], height)
    return float(g["length"]), ny * (float(g["length"]) / g["n"])


def make_grid(cfg):
    g = cfg["grid"]
    return Grid(g["n"], g["length"], g["layout"], g["threads"], height=box_height(g), precision=g["precision"],
                planner=g["fft_planner"])
