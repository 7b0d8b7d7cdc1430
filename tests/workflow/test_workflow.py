"""The Snakemake workflow: lint, dry runs (default, paper, Ciona, SLURM profile) and a real smoke study."""
import json
import os
import re
import shlex
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
import xarray as xr

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def smk(*args, cwd=ROOT, timeout=900):
    return subprocess.run([sys.executable, "-m", "snakemake", "-s", os.path.join(ROOT, "Snakefile"), *args],
                          cwd=cwd, capture_output=True, text=True, timeout=timeout)


def test_lint_clean():
    p = smk("--lint")
    assert p.returncode == 0, p.stdout + p.stderr


def test_snakefmt_clean():
    """The Snakefile and every rule file as snakefmt (the formatter of snakemake-workflows) writes them."""
    files = [os.path.join(ROOT, "Snakefile"), os.path.join(ROOT, "workflow", "rules")]
    p = subprocess.run([sys.executable, "-m", "snakefmt", "--check", *files], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


@pytest.mark.parametrize("cfg", ["config.yaml", "paper.yaml", "ciona.yaml"])
def test_dry_run(tmp_path, cfg):
    p = smk("-n", "-d", str(tmp_path), "--configfile", os.path.join(ROOT, "config", cfg))
    assert p.returncode == 0, p.stdout + p.stderr
    assert "rule simulate" in p.stdout and "rule report" in p.stdout


def readme_study_commands():
    """Every `snakemake ... --configfile config/X.yaml` command the README writes, as written."""
    text = open(os.path.join(ROOT, "README.md")).read()
    return sorted({m.group(0).strip() for m in re.finditer(r"^snakemake [^#\n]*--configfile config/\S+\.yaml[^#\n]*",
                                                           text, re.M)})


def test_every_study_config_has_a_readme_command():
    """A study config is a whole study: the README writes the command that runs each one."""
    named = {re.search(r"config/(\S+\.yaml)", c).group(1) for c in readme_study_commands()}
    assert named >= {f for f in os.listdir(os.path.join(ROOT, "config")) if f.endswith(".yaml")} - {"config.yaml"}


@pytest.mark.parametrize("command", readme_study_commands())
def test_the_readme_study_commands_plan_their_whole_study(tmp_path, command):
    """The README's command, exactly as written (plus -n and a scratch working directory), plans its study:
    `--configfile` alone replaces the default study (no `--replace-workflow-config`: config.yaml is not merged
    under it, so a study in other units, such as config/ciona.yaml, plans as it stands)."""
    args = shlex.split(command)[1:]
    p = smk(*args, "-n", "-d", str(tmp_path))
    assert p.returncode == 0, command + "\n" + p.stdout[-2000:] + p.stderr[-2000:]
    assert "rule simulate" in p.stdout


def test_dry_run_verification_targets(tmp_path):
    p = smk("convergence", "stability", "-n", "-d", str(tmp_path), "--configfile",
            os.path.join(ROOT, "config", "config.yaml"))
    assert p.returncode == 0, p.stdout + p.stderr
    assert "convergence_run" in p.stdout and "stability_bisect" in p.stdout


def test_dry_run_slurm_profile(tmp_path):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    p = smk("-n", "-d", str(tmp_path), "--workflow-profile", os.path.join(ROOT, "workflow", "profiles", "slurm"),
            "--configfile", os.path.join(ROOT, "config", "paper.yaml"), "--jobs", "200")
    assert p.returncode == 0, p.stdout + p.stderr


def test_bad_sweep_config_refused(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: {scene: {type: racetrack}, grid: {n: 64}}\n"
                   "sweeps: {s: {D: [0.1], Wo: [-1.0], stiffness: [1.0]}}\n")
    p = smk("-n", "-d", str(tmp_path), "--configfile", str(bad))
    assert p.returncode == 2
    assert "sweeps.s.Wo" in (p.stdout + p.stderr)


@pytest.mark.parametrize("resolved,key", [("{n: [128]}", "resolved.n: needs at least two"),
                                          ("{n: [256, 128]}", "resolved.n: must be strictly increasing"),
                                          ("{height: 0.5}", "grid.height"),
                                          ("{Wo: [10.0]}", "resolved.Wo: must be a list, each item a number in (0, 3.0]"),
                                          ("{square_check: [{D: 5.0, Wo: 1.0}]}", "resolved.square_check[0]"),
                                          ("{fine: [{D: 0.1, Wo: 0.5}]}", "resolved.fine[0]"),
                                          ("{n: [128.5, 257]}", "resolved.n: must be a list of whole numbers"),
                                          ("{beats: 3.0}", "resolved.beats: unknown key"),   # the former fixed beats
                                          ("{finer_t_end: 0.5}", "resolved.finer_t_end: 0.5 cuts the beat rule short"),
                                          ("{n: [176, 264], height: 0.625}", "resolved (n 176, height 0.625)"),   # 110 rows: 11
                                          ("{replicate: [{D: 1.0, Wo: 1.0}]}", "resolved.replicate[0]"),
                                          ("{stiffness_points: [{D: 0.1, stiffness: 2.0, variant: x}]}",
                                           "resolved.stiffness_points[0].variant")])
def test_bad_resolved_tier_refused_with_exit_2(tmp_path, resolved, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: {scene: {type: racetrack}, grid: {n: 64}}\n"
                   "sweeps: {s: {D: [0.1], Wo: [1.0], stiffness: [1.0]}}\n"
                   f"resolved: {resolved}\n")
    p = smk("-n", "-d", str(tmp_path), "--configfile", str(bad))
    assert p.returncode == 2 and key in p.stderr, p.stdout + p.stderr


# the figures of the smoke study's target `all`
SMOKE_FIGURES = ["fhn_waves", "geometry", "mean_ustar_vs_stiffness", "mean_ustar_vs_wo", "ustar_time_D~0.1",
                 "ustar_time_D~100.0", "ustar_diff_Wo~0.1", "ustar_diff_Wo~10.0", "work_precision",
                 "work_precision_fhn", "stability", "pump_schematic", "pump_flow"]


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    d = tmp_path_factory.mktemp("smoke")
    p = smk("--cores", "2", "-d", str(d), "--configfile", os.path.join(ROOT, "config", "smoke.yaml"))
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    return d


def test_smoke_table_and_figures(smoke):
    res = smoke / "results"
    df = pd.read_csv(res / "tables" / "mean_velocity.csv")
    assert len(df) == 9 and sorted(df.variant.unique()) == ["base", "fixed_occlusion", "pacemaker_only"]
    for col in ("mean_u_star", "std_u_star", "peak_forward_u_star", "peak_backward_u_star",
                "net_volume_per_beat", "wall_time_s", "resolution_error", "hf_power_fraction"):
        assert np.all(np.isfinite(df[col])), col
    base = df[df.variant == "base"]
    replicated = base[base.Wo >= 10.0]           # the second realisations are folded into their base rows
    assert len(replicated) == 2 and replicated.replicate_mean_u_star.notna().all()
    assert (replicated.replicate_mean_u_star != replicated.mean_u_star).all()   # a different realisation
    assert set(replicated.reproducible) == {-1}       # 0.1 beat: no interval, so agreement is not decided
    assert (base[base.Wo < 10].reproducible == -1).all()
    assert (base[base.Wo >= 10].resolution_case == "D=100, Wo=10").all()   # the Wo = 10 convergence case
    assert (base[base.Wo < 10].resolution_case == "D=100, Wo=1").all()
    names = SMOKE_FIGURES
    for n in names:
        for ext in ("png", "pdf"):
            f = res / "figures" / f"{n}.{ext}"
            assert f.exists() and f.stat().st_size > 1000, f
    ds = xr.open_dataset(res / "tables" / "combined.nc")
    assert set(ds.mean_u_star.dims) == {"D", "Wo", "stiffness"}
    report = (res / "report.md").read_text()
    assert "Measured trends" in report and "stability" in report.lower() and "rule `reduce`" in report
    for n in names:
        assert f"figures/{n}.png" in report


def test_smoke_changed_statistic_reruns_the_reduction_not_the_simulations(smoke):
    """The statistics live in analysis/ and the reducing rules take that code as input: an edit of
    analysis/runs/beats.py (a line appended; Snakemake compares checksums, so a touch alone is no edit) plans the
    reduction and what follows, and no simulation. The file is restored byte for byte."""
    beats = os.path.join(ROOT, "analysis", "runs", "beats.py")
    st = os.stat(beats)
    original = open(beats, "rb").read()
    cfg = ("--configfile", os.path.join(ROOT, "config", "smoke.yaml"))
    clean = smk("-n", "-d", str(smoke), *cfg)
    assert clean.returncode == 0 and "rule reduce" not in clean.stdout, clean.stdout
    try:
        with open(beats, "ab") as fh:
            fh.write(b"# an edited statistic\n")
        os.utime(beats, (st.st_atime, time.time() + 1))
        p = smk("-n", "-d", str(smoke), *cfg)
    finally:
        with open(beats, "wb") as fh:
            fh.write(original)
        os.utime(beats, (st.st_atime, st.st_mtime))
    assert p.returncode == 0, p.stderr
    rules = [l.strip() for l in p.stdout.splitlines() if l.strip().startswith("rule ")]
    assert "rule reduce:" in rules and "rule convergence_table:" in rules, rules
    assert not any(r.startswith(("rule simulate", "rule convergence_run", "rule stability_")) for r in rules), rules


def test_smoke_movies_target(smoke):
    """`snakemake movies` makes one movie per `pictures:` run (not part of the default study), one frame per
    stored marker frame."""
    import xarray as xr
    from PIL import Image
    cfg = ("--configfile", os.path.join(ROOT, "config", "smoke.yaml"))
    p = smk("movies", "--cores", "2", "-d", str(smoke), *cfg)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    for D in ("100.0", "0.1"):
        run = smoke / "results" / "runs" / f"D~{D}_Wo~1.0_stiffness~1.0.nc"
        movie = smoke / "results" / "movies" / f"D~{D}_Wo~1.0_stiffness~1.0.gif"
        assert Image.open(movie).n_frames == len(xr.open_dataset(run).marker_time) >= 2


def test_smoke_adding_a_value_adds_only_new_runs(smoke, tmp_path):
    extra = tmp_path / "more.yaml"
    text = open(os.path.join(ROOT, "config", "smoke.yaml")).read().replace(
        "stiffness_sweep: {D: [0.1], Wo: [1.0], stiffness: [0.5, 1.0]}",
        "stiffness_sweep: {D: [0.1], Wo: [1.0], stiffness: [0.5, 1.0, 2.0]}")
    extra.write_text(text)
    p = smk("-n", "-d", str(smoke), "--configfile", str(extra))
    assert p.returncode == 0, p.stderr
    sims = [l for l in p.stdout.splitlines() if l.strip().startswith("rule simulate")]
    assert len(sims) == 1, p.stdout          # only the new stiffness point is simulated
    assert "stiffness~2.0" in p.stdout


def test_smoke_regime_map_target_and_its_report_section(smoke):
    """`snakemake regime_map` adds only the map's new points (D = 1, 10 at Wo = 1; D = 100 is shared with the
    sweep), writes its tables, figures and section; the next `snakemake` puts the section into the report."""
    cfg = ("--configfile", os.path.join(ROOT, "config", "smoke.yaml"))
    dry = smk("-n", "regime_map", "-d", str(smoke), *cfg)
    assert dry.returncode == 0, dry.stderr
    sims = [l for l in dry.stdout.splitlines() if l.strip().startswith("rule simulate")]
    assert len(sims) == 2, dry.stdout
    p = smk("regime_map", "--cores", "2", "-d", str(smoke), *cfg)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    res = smoke / "results"
    t = pd.read_csv(res / "tables" / "regime_map.csv")
    assert sorted(t.D) == [1.0, 10.0, 100.0] and np.isfinite(t.resolution_error).all()
    e = pd.read_csv(res / "tables" / "regime_electro.csv")
    assert e.pulse_speed.is_monotonic_increasing and set(e.D) >= {1.0, 10.0, 100.0, 3.16}
    for n in ("regime_map_lines", "regime_map_grid", "regime_map_electro"):
        assert (res / "figures" / f"{n}.png").stat().st_size > 1000
    p = smk("--cores", "2", "-d", str(smoke), *cfg)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "## Where the bifurcation is" in (res / "report.md").read_text()


def grid_cells(ds):
    """(nx, ny) of the grid a run was made on, from what every run stores (no fields needed): its grid.n and the
    box height it recorded (ny·h of the grid it built, h = grid_length / grid_n)."""
    n = int(ds.attrs["grid_n"])
    return n, int(round(float(ds.attrs["box_height"]) * n / float(ds.attrs["grid_length"])))


def test_grid_cells_reads_the_grid_from_a_run_without_fields():
    ds = xr.Dataset(attrs={"grid_n": 128, "grid_length": 1.0, "box_height": 0.625})
    assert grid_cells(ds) == (128, 80) and grid_cells(ds.assign_attrs(box_height=1.0)) == (128, 128)


def test_smoke_resolved_target_and_its_report_section(smoke):
    """`snakemake resolved`: each point on its own ladder (the N = 64 rung is the default study's own file, no
    second copy), a stiffness point of a sweep variant, the fine point's second realisation, the square-box
    check, the per-point table with its GCI terms, the tier section with the claims at both tiers and the
    comparison figure; the next `snakemake` puts the section into the report beside the claims."""
    cfg = ("--configfile", os.path.join(ROOT, "config", "smoke.yaml"))
    p = smk("resolved", "--cores", "2", "-d", str(smoke), *cfg)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    res = smoke / "results"
    probe = json.loads((res / "resolved" / "machine_probe.json").read_text())     # the machine's speed, first
    assert probe["speed_factor"] > 0 and len(probe["blocks_seconds_per_beat"]) == 9
    t = pd.read_csv(res / "tables" / "resolved.csv")
    assert sorted(zip(t.variant, t.D, t.stiffness)) == [("base", 0.1, 1.0), ("base", 100.0, 1.0),
                                                          ("fixed_occlusion", 0.1, 0.5)]
    assert sorted(t.levels) == ["64/96", "64/96", "64/96/144"]
    assert np.isfinite(t.mean_u_star).all() and np.isfinite(t.resolution_error).all()
    assert (t.fs > 0).all() and (t.resolution_error > 0).all()
    # the smoke runs last 0.1 beat: no statistical error, so the total error is unknown (never silently GCI only)
    assert (np.isnan(t.error_u_star) == np.isnan(t.stat_error)).all()
    known = t[np.isfinite(t.stat_error)]
    assert (known.error_u_star >= known.resolution_error + known.stat_error).all()
    tier_files = sorted(p.name for p in (res / "resolved" / "runs").rglob("*.nc"))
    assert not [f for f in tier_files if f.endswith("_n~64.nc")] and len(tier_files) == 4 + 3   # 64: the study's own
    # resolved.offsets [2, 1]: one shifted run per point at N = 64, averaged into that level
    assert sorted(t.offsets) == ["2/1", "2/1", "2/1/1"]
    shifted = res / "resolved" / "runs" / "base" / "D~0.1_Wo~1.0_stiffness~1.0_n~64_offset~1.nc"
    with xr.open_dataset(shifted) as ds:
        assert json.loads(ds.attrs["config"])["grid"]["offset"] == [0.5, 0.333333]
    with xr.open_dataset(res / "resolved" / "runs" / "base" / "D~100.0_Wo~1.0_stiffness~1.0_n~144.nc") as ds:
        assert grid_cells(ds) == (144, 144)
        assert json.loads(ds.attrs["config"])["scene"]["beats"]["min"] == 1            # the study's beat rule
    rep_file = res / "resolved" / "replicate" / "base" / "D~100.0_Wo~1.0_stiffness~1.0_n~144.nc"
    with xr.open_dataset(rep_file) as ds:                                                # the fine point's
        cfg_rep = json.loads(ds.attrs["config"])                                         # 2nd realisation
        assert grid_cells(ds) == (144, 144) and cfg_rep["scene"]["perturbation"]["amplitude"] > 0
    fine, coarse = t.set_index("D").loc[100.0], t[(t.D == 0.1) & (t.variant == "base")].iloc[0]
    assert np.isfinite(fine.replicate_mean_u_star) and coarse.reproducible == -1
    # two realisations are compared within their statistical errors; unknown ones (0.1-beat runs): -1, never "yes"
    assert fine.reproducible in ((0, 1) if np.isfinite(fine.stat_error_u_star) else (-1,))
    assert fine.spread_u_star == pytest.approx(abs(fine.finest_mean_u_star - fine.replicate_mean_u_star))
    assert (res / "resolved" / "square" / "D~100.0_Wo~10.0_n~64.nc").exists()
    section = (res / "resolved.md").read_text()
    assert "### The claims at both tiers" in section and "resolved Wo <= 3" in section
    assert "### Fitted box against the square box" in section          # (the former-tier gap needs 3 beats)
    # claim a's D = 100 against D = 0.1 at Wo = 1: decided on their paired difference, which shares levels 64/96
    runs = pd.read_csv(res / "tables" / "resolved_runs.csv")
    assert len(runs) == len(tier_files) + 3 and set(runs.offset) == {0, 1}      # + the study's own N = 64 runs
    assert "### Paired differences" in section and "paired Δ=" in section
    assert (res / "figures" / "mean_ustar_vs_wo_resolved.png").stat().st_size > 1000
    p = smk("--cores", "2", "-d", str(smoke), *cfg)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    report = (res / "report.md").read_text()
    assert report.index("## The resolved tier") > report.index("## The paper's claims")


def report_data(html):
    """The data a `snakemake --report` page carries for its JavaScript app: its results (path -> name, labels,
    caption, mime type, data URI), its categories (category -> subcategory -> paths) and its front page (the
    HTML of workflow/report/workflow.rst), each a JSON literal on a line of its own (`var results = {...};`)."""
    def var(name):
        m = re.search(rf"^\s*var {name} = (?=[{{\"])", html, re.M)
        assert m, f"no `var {name}` in the report"
        return json.JSONDecoder().raw_decode(html, m.end())[0]
    return var("results"), var("categories"), var("workflow_desc")


def test_smoke_report(smoke, tmp_path):
    """`snakemake --report` (one self-contained HTML file) holds every figure, table and section the study
    directory has (the other smoke tests may have added the resolved tier, the map and the movies), each with
    its rendered caption, in numbered categories whose first is the verdicts, the claims page its first entry
    and the claims table on the front page."""
    import base64
    out = tmp_path / "report.html"
    p = smk("--report", str(out), "-d", str(smoke), "--configfile", os.path.join(ROOT, "config", "smoke.yaml"))
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    results, categories, front = report_data(out.read_text())
    res = smoke / "results"
    made = {str(f.relative_to(smoke)) for pattern in ("figures/*.png", "tables/*.csv", "tables/*.nc", "movies/*",
                                                       "sections/*.html") for f in res.glob(pattern)}
    made.discard("results/sections/claims_front.html")          # the front page's table, inside workflow.rst
    assert {f"results/figures/{n}.png" for n in SMOKE_FIGURES} <= made
    missing = sorted(made - set(results))
    assert not missing, f"made but not in the report: {missing}"
    for path, entry in results.items():
        assert entry["caption"].strip() and "System Message" not in entry["caption"], path
        assert set(entry["labels"]) == {"result"}, path           # one label: no entries folded into toggles
    assert "System Message" not in front
    # the report's menu sorts the category names: the number in front of each sets the order
    first = sorted(categories)[0]
    assert first == "1. Verdicts" and all(re.match(r"\d\. ", c) for c in categories), sorted(categories)
    entries = sorted((results[p]["labels"]["result"], p) for sub in categories[first].values() for p in sub)
    assert entries[0][1] == "results/sections/claims.html" and "claim" in entries[0][0], entries
    claims = base64.b64decode(results["results/sections/claims.html"]["data_uri"].split("base64,", 1)[1]).decode()
    assert "<table" in claims and "a-signed" in claims and "deciding" in claims
    # the front page opens with the verdicts table
    assert "claim" in front and "<table" in front and front.index("a-signed") < front.index("The study.")
