"""Taylor-Green vortex on the periodic box: fluid only, no structure built. Exact solution for checks."""
import numpy as np

from ..schema import Spec
from ..model import FluidModel, make_grid
from ..simulation import Recorder
from .scene import Scene

SCHEMA = {"amplitude": Spec("number", 1.0, "velocity amplitude U0", lo=0, lo_open=True, units="L T-1")}
NO_STRUCTURE = "fluid only, no structure"
IGNORES = {"fluid.kernel": NO_STRUCTURE + " to spread or interpolate", "output.markers": NO_STRUCTURE,
           "grid.offset": NO_STRUCTURE + " to shift against the grid",
           "output.markers_every": NO_STRUCTURE, "time.safety": NO_STRUCTURE + ": dt: auto is the CFL limit alone"}


def exact(grid, amplitude, nu, t):
    """Exact (u, v) at the nodes of each velocity component (staggered or collocated): stream function
    ψ = (U0/q) sin(kx) sin(qy) with one wave per box side, k = 2π/Lx, q = 2π/Ly (ω = (k² + q²)ψ, so advection
    vanishes), decaying as exp(−ν(k² + q²)t)."""
    k = 2 * np.pi / grid.length_x
    q = 2 * np.pi / grid.length_y
    Xu, Yu = np.meshgrid(*grid.component_coords(0))
    Xv, Yv = np.meshgrid(*grid.component_coords(1))
    if grid.square:
        F = amplitude * np.exp(-2 * nu * k * k * t)
        return np.sin(k * Xu) * np.cos(k * Yu) * F, -np.cos(k * Xv) * np.sin(k * Yv) * F
    F = amplitude * np.exp(-nu * (k * k + q * q) * t)
    return np.sin(k * Xu) * np.cos(q * Yu) * F, -(k / q) * np.cos(k * Xv) * np.sin(q * Yv) * F


def build(cfg):
    grid = make_grid(cfg)
    fl = cfg["fluid"]
    model = FluidModel(grid, fl["rho"], fl["mu"], scheme=cfg["time"]["scheme"])
    A, nu = cfg["scene"]["amplitude"], fl["mu"] / fl["rho"]
    model.fluid.set_velocity(*exact(grid, A, nu, 0.0))

    def sample(m):
        ue, ve = exact(grid, A, nu, m.t)
        u, v = m.fluid.u
        return {"error_linf": max(np.abs(u - ue).max(), np.abs(v - ve).max()),
                "kinetic_energy": 0.5 * fl["rho"] * np.sum(u * u + v * v) * grid.h**2}
    meta = {"error_linf": ((), "L T-1", "max-norm velocity error against the exact Taylor-Green solution"),
            "kinetic_energy": ((), "M L2 T-2", "kinetic energy of the box")}
    rec = Recorder("time", cfg["output"]["every"], sample, meta)
    return Scene(model, "Taylor-Green vortex", [rec], u_scale=A)
