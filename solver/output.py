"""NetCDF output: variables with units and long_name, provenance attributes, atomic write (temp + rename)."""
import datetime
import json
import os
import subprocess

import numpy as np
import xarray as xr

from . import __version__

# Non-dimensional time (time units of the config; beats for the racetrack). No standard_name "time": CF requires
# a time with that standard name to have units "<unit> since <epoch>", which a non-dimensional clock has not.
TIME_ATTRS = {"units": "1", "long_name": "simulated time (non-dimensional time units; beats for the racetrack)",
              "axis": "T"}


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
        "Conventions": "CF-1.10",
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
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=enc)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
