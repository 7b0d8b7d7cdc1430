"""Scene registry: each scene module declares SCHEMA (its `scene.*` keys), optional check(cfg), and
build(cfg) -> Scene. A scene builds only the parts it declares."""
import numpy as np

from . import ellipse, fhn_cable, racetrack, taylor_green
from ..output import dimension_exponents
from ..schema import ConfigError
from ..simulation import Recorder
from .scene import Scene  # noqa: F401 (re-exported)

SCENES = {"taylor_green": taylor_green, "ellipse": ellipse, "fhn_cable": fhn_cable, "racetrack": racetrack}


# output.fields entry -> (NetCDF variable name, units, long_name). The short config names are not used in the
# file: `v` would collide with the FHN potential the racetrack records.
FIELD_META = {"u": ("velocity_x", "L T-1", "x velocity"), "v": ("velocity_y", "L T-1", "y velocity"),
              "p": ("pressure", "M T-2", "pressure"), "omega": ("vorticity", "T-1", "vorticity")}
FIELD_GET = {"u": lambda fl: fl.u[0], "v": lambda fl: fl.u[1], "p": lambda fl: fl.pressure(),
             "omega": lambda fl: fl.vorticity()}


def field_dims(grid, field):
    """(y dimension, x dimension) of a stored field: where it lives on the grid. Collocated: all at the nodes
    (y, x). Staggered (MAC, grid.offsets): u on the x-faces ((i+½)h, jh) -> (y, x_face); v on the y-faces
    (ih, (j+½)h) -> (y_face, x); p at the nodes; ω = ∂v/∂x − ∂u/∂y at the cell corners -> (y_face, x_face)."""
    if not grid.staggered:
        return ("y", "x")
    return {"u": ("y", "x_face"), "v": ("y_face", "x"), "p": ("y", "x"), "omega": ("y_face", "x_face")}[field]


def grid_coords(grid, dims):
    """NetCDF coordinates of the grid dimensions in `dims` (nodes x_i = i·h; faces x_i + h/2)."""
    what = {"x": ("x", 0.0, "x coordinate of grid nodes"), "y": ("y", 0.0, "y coordinate of grid nodes"),
            "x_face": ("x", 0.5, "x coordinate of the x-faces, x + h/2 (MAC grid: x velocity, vorticity)"),
            "y_face": ("y", 0.5, "y coordinate of the y-faces, y + h/2 (MAC grid: y velocity, vorticity)")}
    out = {}
    for d in dims:
        axis, off, long_name = what[d]
        nodes = grid.x if axis == "x" else grid.y         # nx x nodes, ny y nodes (a rectangular box)
        out[d] = (nodes + off * grid.h, {"units": "L", "long_name": long_name, "axis": axis.upper()})
    return out


def add_output_recorders(scene, cfg):
    """Field and marker recorders requested by `output` (only for models with a fluid / a structure), then
    check_output_names: a clash is refused here, before the first step. Each field is stored on the points
    where it lives (field_dims)."""
    out, m = cfg["output"], scene.model
    fields = list(out["fields"])
    if fields and hasattr(m, "fluid"):
        g = m.grid

        def sample(model):
            return {FIELD_META[f][0]: FIELD_GET[f](model.fluid) for f in fields}
        if "p" in fields:
            m.fluid.store_pressure = True
        dims = {f: field_dims(g, f) for f in fields}
        meta = {FIELD_META[f][0]: (dims[f], FIELD_META[f][1], FIELD_META[f][2]) for f in fields}
        scene.recorders.append(Recorder("field_time", out["fields_every"], sample, meta, keep=out["keep_last"]))
        scene.coords.update(grid_coords(g, sorted({d for dd in dims.values() for d in dd})))
    if out["markers"] and hasattr(m, "structure"):
        st = m.structure
        meta = {"X": (("point",), "L", "Lagrangian x position"), "Y": (("point",), "L", "Lagrangian y position")}
        scene.recorders.append(Recorder("marker_time", out["markers_every"],
                                        lambda model: {"X": model.X[:, 0], "Y": model.X[:, 1]}, meta,
                                        keep=out["keep_last"]))
        scene.coords["point"] = (np.arange(st.nb), {"units": "1", "long_name": "Lagrangian point index"})
        scene.static["group"] = (("point",), np.array([st.group_names[g] for g in st.group_of_point]),
                                 {"units": "1", "long_name": "structure group of each point"})
    check_output_names(scene)
    return scene


def output_names(scene):
    """NetCDF name -> what writes it: recorder time coordinates and variables, extra coordinates, statics."""
    owners = {}
    for r in scene.recorders:
        owners.setdefault(r.dim, []).append(f"the time coordinate of recorder {r.dim!r}")
        for name in r.meta:
            owners.setdefault(name, []).append(f"recorder {r.dim!r}")
    for name in scene.coords:
        owners.setdefault(name, []).append("a scene coordinate")
    for name in scene.static:
        owners.setdefault(name, []).append("a static variable")
    return owners


def check_output_names(scene):
    """ConfigError unless every output name is unique, every recorded dimension has a coordinate and every
    variable's units are a dimension formula (otherwise the NetCDF writer would fail after the whole run)."""
    errors = [f"output: NetCDF name {name!r} is written by {' and by '.join(who)} (names must be unique)"
              for name, who in output_names(scene).items() if len(who) > 1]
    for r in scene.recorders:
        for name, (dims, _, _) in r.meta.items():
            errors += [f"output: variable {name!r} of recorder {r.dim!r} has dimension {d!r}, which is "
                       "not a scene coordinate" for d in dims if d not in scene.coords]
    units = {name: u for r in scene.recorders for name, (_, u, _) in r.meta.items()}
    units.update({name: attrs.get("units") for name, (_, attrs) in scene.coords.items()})
    units.update({name: attrs.get("units") for name, (_, _, attrs) in scene.static.items()})
    for name, u in units.items():                # solver/output.py writes them as the run's unit system
        try:
            dimension_exponents(u)
        except ValueError as e:
            errors.append(f"output: variable {name!r}: {e}")
    if errors:
        raise ConfigError(errors)
