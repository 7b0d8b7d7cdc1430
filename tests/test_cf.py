"""The run files against the IOOS compliance checker (`compliance-checker --test cf:1.10`), offline.

Every scene's file (tiny grids, a few steps) has no checker error but the one documented deviation (solver/README.md,
"What a run writes"): the simulation clock `time` has no calendar epoch, so it is not a CF time coordinate, and the
checker's 5.1 wants a dimension named `time` to have standard_name "time". Its warnings are allowed. Planted defects
(a _FillValue on a coordinate, the old dimension-symbol units) are reported, so these tests can fail.

The checker only fetches a CF standard-name table when a file names another table version in
`standard_name_vocabulary`; here the network is cut (socket connect and the download raise) and the packaged table
is named through CF_STANDARD_NAME_TABLE, so a run that tried the network would still check against the same table."""
import socket
import warnings

import numpy as np
import pytest
import xarray as xr

cc_suite = pytest.importorskip("compliance_checker.suite", reason="compliance-checker is a test dependency")
cc_util = pytest.importorskip("compliance_checker.cf.util")

CHECK = "cf:1.10"
# (section, message) of the one checker error the files keep on purpose (solver/output.py: CONVENTIONS_NOTE)
DEVIATION = {("§5.1 Independent Latitude, Longitude, Vertical, and Time Axes",
              "Coordinate variable 'time' should have standard_name='time', found: 'None'")}

OUT = {"every": 1}
SCENES = {
    "taylor_green": {"scene": {"type": "taylor_green"}, "grid": {"n": 16}, "time": {"dt": 0.01, "t_end": 0.04},
                     "output": {**OUT, "fields": ["u", "v", "p", "omega"], "fields_every": 2}},
    "ellipse": {"scene": {"type": "ellipse"}, "grid": {"n": 16}, "time": {"dt": "auto", "t_end": 0.002},
                "output": {**OUT, "fields": ["u", "v", "p", "omega"], "fields_every": 2, "markers": True,
                           "markers_every": 2}},
    "fhn_cable": {"scene": {"type": "fhn_cable", "D": 100.0}, "time": {"t_end": 0.02}, "output": {"every": 5}},
    "racetrack": {"scene": {"type": "racetrack", "beats": {"min": 1, "average": 1, "transient": 0}},
                  "grid": {"n": 64}, "time": {"dt": "auto", "t_end": 0.005},
                  "output": {"every": 5, "fields": ["u", "v", "p", "omega"], "fields_every": 10, "markers": True,
                             "markers_every": 10}},
}


@pytest.fixture
def offline(monkeypatch):
    """No network for the checker: a connect or a standard-name download raises; the packaged table is used."""
    from importlib.resources import files

    def refuse(*args, **kwargs):
        raise OSError("network disabled in tests/test_cf.py")
    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(cc_util, "download_cf_standard_name_table", refuse)
    table = files("compliance_checker") / "data" / "cf-standard-name-table.xml"
    assert table.is_file()
    monkeypatch.setenv("CF_STANDARD_NAME_TABLE", str(table))


def check(path):
    """(errors, warnings, exceptions) of `compliance-checker --test cf:1.10 path`: the (section, message) pairs of
    its failed high-priority ("Errors") and medium-priority ("Warnings") results, and the checks that raised."""
    suite = cc_suite.CheckSuite()
    with warnings.catch_warnings():              # the IOOS SOS checkers' import-time deprecation
        warnings.simplefilter("ignore", DeprecationWarning)
        suite.load_all_available_checkers()
    ds = suite.load_dataset(str(path))
    try:
        groups, raised = suite.run_all(ds, [CHECK], skip_checks=[])[CHECK]
        report = suite.serialize(suite.build_structure(CHECK, groups, str(path)))
    finally:
        ds.close()

    def failed(priority):
        return [(r["name"], m) for r in report[priority] if r["value"][0] < r["value"][1]
                for m in (r["msgs"] or ["(no message)"])]
    return failed("high_priorities"), failed("medium_priorities"), {k: repr(e) for k, (e, _) in raised.items()}


def describe(errors, warnings, raised):
    return "\n".join(["checker errors:"] + [f"  {s}: {m}" for s, m in errors] + ["checker warnings:"] +
                     [f"  {s}: {m}" for s, m in warnings] + ["checks that raised:"] +
                     [f"  {k}: {v}" for k, v in raised.items()])


def assert_passes(path):
    errors, warnings, raised = check(path)
    unexplained = [e for e in errors if e not in DEVIATION]
    assert not unexplained and not raised, f"{path}:\n" + describe(errors, warnings, raised)


def write_run(run_cli, name, cfg):
    p, out = run_cli(cfg, name=f"{name}.nc")
    assert p.returncode == 0, p.stderr
    return out


@pytest.mark.parametrize("name", sorted(SCENES))
def test_run_file_passes_cf_checker(run_cli, offline, name):
    out = write_run(run_cli, name, SCENES[name])
    assert_passes(out)
    with xr.open_dataset(out) as ds:
        assert "standard_name_vocabulary" not in ds.attrs          # nothing for the checker to download
        assert ds.attrs["Conventions"] != "CF-1.10" and "CF-1.10 except" in ds.attrs["conventions_note"]
        assert ds.attrs["unit_system"] == "nondimensional"
        for k, v in ds.variables.items():
            assert v.attrs["units"] == "1" and v.attrs["long_name"], k
        assert not [c for c in ds.coords if "_FillValue" in ds[c].encoding]


def test_si_run_file_passes_cf_checker(run_cli, offline):
    """output.units: SI (config/ciona.yaml's units): UDUNITS strings, and the same checker result."""
    cfg = {**SCENES["racetrack"], "output": {**SCENES["racetrack"]["output"], "units": "SI"}}
    out = write_run(run_cli, "racetrack_si", cfg)
    assert_passes(out)
    with xr.open_dataset(out) as ds:
        expect = {"u_mean": "m s-1", "u_star": "1", "flux": "m2 s-1", "diameter": "m", "area": "m2", "dt": "s",
                  "time": "s", "beat_time": "s", "x": "m", "velocity_x": "m s-1", "vorticity": "s-1",
                  "pressure": "kg m-1 s-2", "net_force": "kg s-2", "muscle_impulse": "kg m-1 s-1",
                  "muscle_peak_stiffness": "kg m-1 s-2", "v_cable": "1", "cable_node": "1"}
        assert {k: ds[k].attrs["units"] for k in expect} == expect
        assert ds.net_force.attrs["physical_dimension"] == "M L T-2" and ds.time.dtype.kind == "f"


@pytest.fixture
def good_file(run_cli):
    return write_run(run_cli, "taylor_green", SCENES["taylor_green"])


def rewrite(src, dst, change):
    """A copy of the run file with one defect planted by `change(ds, encoding)`."""
    with xr.open_dataset(src, decode_times=False) as ds:
        ds = ds.load()
    enc = {c: {"_FillValue": None} for c in ds.coords}
    change(ds, enc)
    ds.to_netcdf(dst, encoding=enc)
    return dst


def test_checker_rejects_a_fill_value_on_a_coordinate(good_file, tmp_path, offline):
    def plant(ds, enc):
        enc["time"] = {"_FillValue": np.nan}
    errors, _, _ = check(rewrite(good_file, tmp_path / "fill.nc", plant))
    assert ("§2.5.1. Missing data, valid and actual range of data",
            "The coordinate variable 'time' must not have the _FillValue attribute.") in errors, errors


def test_checker_rejects_dimension_symbol_units(good_file, tmp_path, offline):
    def plant(ds, enc):
        ds["kinetic_energy"].attrs["units"] = "M T-1"
    errors, _, _ = check(rewrite(good_file, tmp_path / "units.nc", plant))
    assert ("§3.1 Units", 'units for kinetic_energy, "M T-1" are not recognized by UDUNITS') in errors, errors
    with pytest.raises(AssertionError, match="not recognized by UDUNITS"):
        assert_passes(tmp_path / "units.nc")


def test_checker_rejects_a_time_without_epoch_claimed_as_cf_time(good_file, tmp_path, offline):
    """What the files avoid: standard_name time (or axis T) on a clock without "<unit> since <date>"."""
    def plant(ds, enc):
        ds["time"].attrs.update(standard_name="time", axis="T")
    errors, _, _ = check(rewrite(good_file, tmp_path / "time.nc", plant))
    assert ("§4.4 Time Coordinate", "time does not have correct time units") in errors, errors


def test_unknown_unit_formula_refused_before_the_run(monkeypatch):
    """A variable whose units are not a dimension formula (say the old "FHN length") is refused by prepare."""
    from solver import scenes
    from solver.config import ConfigError, resolve
    from solver.run import prepare
    monkeypatch.setitem(scenes.FIELD_META, "u", ("velocity_x", "FHN length", "x velocity"))
    with pytest.raises(ConfigError, match="velocity_x"):
        prepare(resolve({**SCENES["taylor_green"], "output": {"fields": ["u"]}}))


def test_units_strings():
    from solver.output import units_string
    assert units_string("M L-1 T-2", "SI") == "kg m-2 s-2" and units_string("M L2 T-2", "SI") == "kg m s-2"
    assert units_string("1", "SI") == "1" and units_string("L T-1", "nondimensional") == "1"
    for bad in ("M T-1 T", "FHN length", "", "L T-1/2"):
        with pytest.raises(ValueError):
            units_string(bad, "SI")


def test_combined_table_passes_cf_checker_with_no_error(run_cli, offline, tmp_path):
    """results/tables/combined.nc (analysis.tables.reduce) has no clock, so it claims CF-1.10 and the checker
    reports no error at all; its columns are in the runs' unit system."""
    from analysis.tables.reduce import reduce
    runs = []
    for D in (0.1, 100.0):
        cfg = {**SCENES["racetrack"], "scene": {**SCENES["racetrack"]["scene"], "D": D}}
        run = tmp_path / "runs" / f"D~{D}_Wo~1.0_stiffness~1.0.nc"      # the study's layout: variant "base"
        run.parent.mkdir(exist_ok=True)
        write_run(run_cli, f"D~{D}", cfg).rename(run)
        runs.append(str(run))
    nc = tmp_path / "tables" / "combined.nc"
    reduce(runs, str(tmp_path / "tables" / "mean_velocity.csv"), str(nc), n_default=64)
    errors, warnings, raised = check(nc)
    assert not errors and not raised, describe(errors, warnings, raised)
    with xr.open_dataset(nc) as ds:
        assert ds.attrs["Conventions"] == "CF-1.10" and ds.attrs["unit_system"] == "nondimensional"
        assert ds.k_m.attrs["units"] == "1" and ds.k_m.attrs["physical_dimension"] == "M L-1 T-2"
        assert ds.wall_time_s.attrs["units"] == "s"
