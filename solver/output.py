"""NetCDF output: variables with units and long_name, provenance attributes, atomic write (temp + rename)."""
import datetime
import json
import os
import re
import subprocess

import numpy as np
import xarray as xr

from . import __version__

# Units. Every recorded quantity declares its dimension as a formula in M (mass per unit depth: the model is 2D),
# L (length) and T (time), e.g. "L T-1", or "1"; the file's `units` are those of the run's unit system
# (output.units): "nondimensional" writes "1" (the numbers are in the config's consistent units, which have no
# UDUNITS name) and keeps the formula in the attribute `physical_dimension`; "SI" writes the UDUNITS string
# (M = kg m-1, L = m, T = s: "L T-1" -> "m s-1"). FHN quantities are in the cable's own units ("1") in both.
UNIT_SYSTEMS = ("nondimensional", "SI")
SI_BASE = {"M": {"kg": 1, "m": -1}, "L": {"m": 1}, "T": {"s": 1}}
_TOKEN = re.compile(r"([MLT])(-?[0-9]+)?")

# The simulation clock of every recorder (time, cable_time, beat_time, field_time, marker_time): time since the
# start of the run in the config's time unit. Not a CF time coordinate (no calendar epoch, so no units
# "<unit> since <date>", no standard_name "time", no axis "T"): solver/README.md, "What a run writes".
TIME_ATTRS = {"units": "T", "long_name": "simulated time since the start of the run, in the config's time unit "
                                         "(a racetrack beat lasts 1/scene.frequency, an fhn_cable beat 1)"}
CONVENTIONS = "heartpump-1"
CONVENTIONS_NOTE = (
    "CF-1.10 except the time coordinates: they are the simulation's clock since the start of the run, which has "
    "no calendar epoch (and, in a non-dimensional run, no time unit), so they have no units '<unit> since <date>' "
    "(CF 4.4), no standard_name 'time' and no axis 'T'; compliance-checker --test cf:1.10 reports this as its one "
    "failed check (5.1: the dimension 'time' has no standard_name 'time'). solver/README.md, 'What a run writes'.")
UNITS_NOTE = {
    "nondimensional": "non-dimensional: every number is in the config's consistent units (M mass per unit "
                      "depth, L length, T time; the default racetrack: L the box side, T one beat 1/f, M = rho L2 "
                      "with rho = 1), so units are '1' and each dimensional variable's physical_dimension gives its "
                      "dimension in M, L, T",
    "SI": "SI units (output.units: SI), 2D quantities per metre of depth (mass per unit depth in kg m-1); "
          "physical_dimension gives each variable's dimension in M, L, T"}
FHN_NOTE = "FHN cable variables (v, w, front, reach, cable positions) are in the FitzHugh-Nagumo cable's own units"


def dimension_exponents(formula):
    """{"M": a, "L": b, "T": c} of a dimension formula ("1", "L", "M L-1 T-2", ...); ValueError otherwise."""
    if not isinstance(formula, str) or not formula.strip():
        raise ValueError(f"units {formula!r}: not a dimension formula")
    exps = {"M": 0, "L": 0, "T": 0}
    if formula.strip() == "1":
        return exps
    for tok in formula.split():
        m = _TOKEN.fullmatch(tok)
        if not m or exps[m.group(1)]:
            raise ValueError(f"units {formula!r}: not a dimension formula of M, L, T (token {tok!r})")
        exps[m.group(1)] = int(m.group(2) or 1)
    return exps


def units_string(formula, system):
    """The UDUNITS string of a dimension formula in the unit system ("1" for a non-dimensional run)."""
    exps = dimension_exponents(formula)
    if system == "nondimensional":
        return "1"
    if system != "SI":
        raise ValueError(f"unit system {system!r}: one of {', '.join(UNIT_SYSTEMS)}")
    si = {"kg": 0, "m": 0, "s": 0}
    for sym, e in exps.items():
        for unit, k in SI_BASE[sym].items():
            si[unit] += k * e
    parts = [u if e == 1 else f"{u}{e}" for u, e in si.items() if e]
    return " ".join(parts) or "1"


def unit_attrs(attrs, system):
    """Variable attributes with `units` (a dimension formula) written in the unit system, and the formula kept
    as `physical_dimension` when the quantity has one."""
    out = dict(attrs)
    formula = out["units"]
    out["units"] = units_string(formula, system)
    if formula.strip() != "1":
        out["physical_dimension"] = formula
    return out


def apply_units(ds, system):
    """Every variable's `units` (dimension formulas, as recorded) in the run's unit system; in place."""
    for name in ds.variables:
        if "units" in ds[name].attrs:
            ds[name].attrs = unit_attrs(ds[name].attrs, system)
    ds.attrs.update({"unit_system": system, "units_note": UNITS_NOTE[system] + "; " + FHN_NOTE})
    return ds


def git_commit():
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        out = subprocess.run(["git", "-C", here, "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
        commit = out.stdout.strip() if out.returncode == 0 else "unknown"
        dirty = subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5).stdout.strip()
        return commit + ("-dirty" if dirty and commit != "unknown" else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def recorder_dataset(rec, coords):
    data_vars = {}
    for name, (dims, units, long_name) in rec.meta.items():
        vals = np.array(rec.data[name], dtype=float)
        shape = (len(rec.t),) + tuple(len(coords[d][0]) for d in dims)
        data_vars[name] = ((rec.dim,) + tuple(dims), vals.reshape(shape),
                           {"units": units, "long_name": long_name})
    c = {rec.dim: (rec.dim, np.array(rec.t, dtype=float), dict(TIME_ATTRS))}
    for d in {d for dims, _, _ in rec.meta.values() for d in dims}:
        vals, attrs = coords[d]
        c[d] = (d, np.asarray(vals), attrs)
    return xr.Dataset(data_vars, coords=c)


def _clean_attr(v):
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, (dict, list, tuple)) or v is None:
        return json.dumps(v)
    return v


def build_dataset(recorders, coords, cfg, run_attrs, title):
    ds = xr.merge([recorder_dataset(r, coords) for r in recorders], compat="no_conflicts", join="outer")
    attrs = {
        "Conventions": CONVENTIONS,
        "conventions_note": CONVENTIONS_NOTE,
        "title": title,
        "source": f"heartpump solver {__version__}",
        "solver_version": __version__,
        "git_commit": git_commit(),
        "history": f"{datetime.datetime.now(datetime.timezone.utc).isoformat()} python -m solver run",
        "references": "Battista & Miller, Bifurcations in valveless pumping techniques from a coupled "
                      "fluid-structure-electrophysiology model in heart development",
        "config": json.dumps(cfg, sort_keys=True),
    }
    for section in ("grid", "fluid", "time"):
        for k, v in cfg[section].items():
            attrs[f"{section}_{k}"] = _clean_attr(v)
    for k, v in cfg["scene"].items():
        if not isinstance(v, dict):
            attrs[f"scene_{k}"] = _clean_attr(v)
        else:
            for k2, v2 in v.items():
                attrs[f"scene_{k}_{k2}"] = _clean_attr(v2)
    attrs.update({k: _clean_attr(v) for k, v in run_attrs.items()})
    ds.attrs = attrs
    return ds


def write_atomic(ds, path):
    """Write to a temporary name in the same directory, then rename: a killed job leaves no `path`."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    tmp = os.path.join(d, f".{os.path.basename(path)}.tmp-{os.getpid()}")
    enc = {v: {"zlib": True, "complevel": 4, **({"dtype": "float32"} if "field_time" in ds[v].dims else {})}
           for v in ds.data_vars}            # stored grid fields (pictures) in single precision: half the bytes
    # no _FillValue on coordinates (CF 2.5.1: a coordinate has no missing values; xarray would write NaN)
    enc.update({c: {"_FillValue": None} for c in ds.coords})
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=enc)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
