"""Side by side with Waldrop & Miller's C program: the same measures of its Ciona run and of
heartpump's mirror of it (analysis/ciona_model.mirror_config) at one grid size N.

    python -m analysis.peers.ciona_compare --c-dir DIR --n N (--heartpump-run RUN.nc | --run-heartpump) --out OUTDIR
                                     [--beats 2]
    python -m analysis.peers.ciona_compare mirror --n N [--beats 2] [--D 100] [--variant NAME] [--frames-per-beat 50]
                                                          [--offset OX OY | --c-grid]
                                                          --out mirror_nN.yaml
                                                                         # the raw solver config
    python -m analysis.peers.ciona_compare combine OUTDIR/ciona_compare_n*.json [--out FILE.md]
    python -m analysis.peers.ciona_compare study --n N --run D:LABEL=PATH [--run ...] --out OUTDIR
                                                  # many beats and D: per beat, settled, attribution (ciona_study.py)
    python -m analysis.peers.ciona_compare calibrate RUN.nc [...]   # the deep-occlusion front's depth
    python -m analysis.peers.ciona_compare startup --window 0.1 --run N:LABEL=PATH [...] --out OUTDIR
                                                  # both codes over their first beats per N, and sub-grid copies (ciona_startup.py)

Writes OUTDIR/ciona_compare_n{N}.md (one row per quantity, both codes side by side), .json (every scalar and
the U*(t), occlusion and area series of both), ciona_ustar_n{N}.csv and ciona_overlay_n{N}.png (U*(t) of both).
`combine` puts several N into one table with the gap heartpump − C per N. Bad input (a missing file, a C
directory whose grid is not --n, a run without fields or markers) exits 2 naming it. The measures:
analysis/peers/ciona_measures.py; the readers and the coordinate conventions: analysis/peers/ciona_read.py."""
import argparse
import json
import math
import os
import sys

import numpy as np

from analysis.peers import ciona_model as cm
from analysis.peers.ciona_measures import measures
from analysis.peers.ciona_read import BadInput, read_c, read_heartpump

FRAME_STEPS = cm.STEPS_PER_BEAT // 50          # the C's frame interval with the orchestrated edit: T/50
# (label, key, index into a per-beat list or None, format)
ROWS = [("mean U* beat 1", "mean_u_star_beat", 0, "{:+.4f}"), ("mean U* beat 2", "mean_u_star_beat", 1, "{:+.4f}"),
        ("mean U* beat 2, heartpump's own section diagnostic (IB kernel)", "own_u_star_beat", 1, "{:+.4f}"),
        ("peak occlusion 1 − min gap/d (whole run)", "peak_occlusion", None, "{:.3f}"),
        ("peak occlusion beat 1", "peak_occlusion_beat", 0, "{:.3f}"),
        ("peak occlusion beat 2", "peak_occlusion_beat", 1, "{:.3f}"),
        ("contraction front (gap < 0.9 d) reach, fraction of the straight", "front_gap_reach", None, "{:.3f}"),
        ("contraction front speed, straights per beat", "front_gap_speed", None, "{:.3f}"),
        ("contraction front speed, m/s", "front_gap_speed_m_s", None, "{:.3g}"),
        ("FHN front (v >= 0.5) reach, fraction of the straight", "front_fhn_reach", None, "{:.3f}"),
        ("FHN front speed, straights per beat", "front_fhn_speed", None, "{:.3f}"),
        ("flexible-straight tube area at t = 0, mm²", "area_initial_mm2", None, "{:.4f}"),
        ("tube area (max − min)/mean", "area_range_over_mean", None, "{:.4f}"),
        ("tube area max/min", "area_max_over_min", None, "{:.4f}"),
        ("section width (inner to outer wall) / d", "section_width_over_d", None, "{:.4f}"),
        ("ms per step (start-up included in both)", "ms_per_step", None, "{:.3f}"), ("wall s per beat", "s_per_beat", None, "{:.1f}")]


def value(m, key, idx):
    """A row's number from one code's measures, or None."""
    if m is None:
        return None
    v = m.get(key) if key != "area_initial_mm2" else m["area_initial"] * 1e6
    if isinstance(v, list):
        v = v[idx] if idx is not None and idx < len(v) else None
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else v


def cell(v, fmt):
    return "—" if v is None else fmt.format(v)


def matched(c, hp):
    """U* of both codes at the C's frame times (nearest heartpump frame): (max |Δt| in steps, RMS of the gap)."""
    tc, th = np.array(c["t_beats"]), np.array(hp["t_beats"])
    j = np.abs(th[None, :] - tc[:, None]).argmin(axis=1)
    dt_steps = float(np.abs(th[j] - tc).max() * cm.STEPS_PER_BEAT)
    gap = np.array(hp["u_star"])[j] - np.array(c["u_star"])
    return dt_steps, float(np.sqrt(np.mean(gap ** 2)))


def table(n, c, hp, beats):
    """The Markdown table of one N."""
    lines = [f"# Ciona model, C program and heartpump's mirror, N = {n} ({beats:g} beats)", "",
             "| quantity | C program | heartpump | heartpump − C |", "|---|---|---|---|"]
    for label, key, idx, fmt in ROWS:
        a, b = value(c, key, idx), value(hp, key, idx)
        diff = None if a is None or b is None else b - a
        lines.append(f"| {label} | {cell(a, fmt)} | {cell(b, fmt)} | {cell(diff, fmt)} |")
    if c and hp:
        dt_steps, rms = matched(c, hp)
        lines.append(f"| RMS of U*(t) heartpump − C at the C's frame times (frames ≤ {dt_steps:.0f} steps apart) "
                     f"| | | {rms:.4f} |")
    lines += ["", "U* = U/(d f) through the top straight's mid cross-section (bilinear, "
              "analysis/peers/ciona_measures.py), positive in the wave's direction; the same function for both codes. "
              "The C writes no FHN potential: its FHN rows are —."]
    for m in (c, hp):
        for note in (m or {}).get("notes", []):
            lines.append(f"* {m['code']}: {note}")
    for m in (c, hp):
        if m:
            lines.append(f"* {m['code']} timing: {m['timing_source']}")
    return "\n".join(lines) + "\n"


def overlay(path, n, c, hp):
    """U*(t) of both codes in one figure."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for m, style in ((c, "k-"), (hp, "r--")):
        if m:
            ax.plot(m["t_beats"], m["u_star"], style, label=m["code"])
    ax.axhline(0, color="grey", lw=0.5)
    ax.set(xlabel="t f (beats)", ylabel="U* = U/(d f)", title=f"Ciona model, N = {n}: U* through the top straight")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_series_csv(path, c, hp):
    import pandas as pd
    frames = [pd.DataFrame({"code": m["code"], "t_beats": m["t_beats"], "u_star": m["u_star"],
                            "occlusion": m["occlusion"], "area": m["area"]}) for m in (c, hp) if m]
    pd.concat(frames).to_csv(path, index=False)


def run_mirror(n, beats, out_dir):
    """Run heartpump's mirror of the C model at grid size n (one thread) and return the run file."""
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from solver.config import ConfigError, resolve
    from solver.run import run
    try:
        cfg = resolve(cm.mirror_config(n, beats, FRAME_STEPS))
    except ConfigError as e:
        raise BadInput(f"the mirror config at N = {n}: " + "; ".join(e.errors)) from None
    path = os.path.join(out_dir, f"heartpump_mirror_n{n}.nc")
    run(cfg, path)
    return path


def compare(args):
    os.makedirs(args.out, exist_ok=True)
    c = measures(read_c(args.c_dir, args.n, args.beats), args.beats) if args.c_dir else None
    hp_path = run_mirror(args.n, args.beats, args.out) if args.run_heartpump else args.heartpump_run
    hp = measures(read_heartpump(hp_path), args.beats) if hp_path else None
    stem = os.path.join(args.out, f"ciona_compare_n{args.n}")
    with open(stem + ".md", "w") as fh:
        fh.write(table(args.n, c, hp, args.beats))
    with open(stem + ".json", "w") as fh:
        json.dump({"n": args.n, "beats": args.beats, "C": c, "heartpump": hp, "heartpump_run": hp_path}, fh)
    write_series_csv(os.path.join(args.out, f"ciona_ustar_n{args.n}.csv"), c, hp)
    overlay(os.path.join(args.out, f"ciona_overlay_n{args.n}.png"), args.n, c, hp)
    print(open(stem + ".md").read())
    return 0


def combine(paths, out=None):
    """One table over several N: each quantity's C and heartpump values and their gap per N."""
    runs = []
    for p in paths:
        try:
            runs.append(json.load(open(p)))
        except (OSError, ValueError) as e:
            raise BadInput(f"{p}: not a ciona_compare JSON ({e})") from None
    runs.sort(key=lambda r: r["n"])
    ns = [r["n"] for r in runs]
    head = " | ".join(f"N = {n}: C / heartpump / gap" for n in ns)
    lines = ["# Ciona model: C program and heartpump's mirror against N", "", f"| quantity | {head} |",
             "|---|" + "---|" * len(ns)]
    for label, key, idx, fmt in ROWS:
        cells = []
        for r in runs:
            a, b = value(r.get("C"), key, idx), value(r.get("heartpump"), key, idx)
            cells.append(f"{cell(a, fmt)} / {cell(b, fmt)} / {cell(None if a is None or b is None else b - a, fmt)}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    if out:
        with open(out, "w") as fh:
            fh.write(text)
    print(text)
    return 0


def frame_steps(per_beat):
    """Steps between frames for `per_beat` frames a beat; BadInput unless it divides the C's steps a beat."""
    if per_beat < 1 or cm.STEPS_PER_BEAT % per_beat:
        raise BadInput(f"--frames-per-beat {per_beat}: it must divide the C's {cm.STEPS_PER_BEAT} steps a beat "
                       "(for example 50, 250 or 750)")
    return cm.STEPS_PER_BEAT // per_beat


def parser():
    p = argparse.ArgumentParser(prog="python -m analysis.peers.ciona_compare", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--c-dir", help="the C program's run directory (velv_valveless_test, markers_valveless_test, "
                   "time.log of /usr/bin/time -v)")
    p.add_argument("--n", type=int, required=True, help="grid size N of both runs")
    hp = p.add_mutually_exclusive_group()
    hp.add_argument("--heartpump-run", help="a heartpump run NetCDF of the mirror config")
    hp.add_argument("--run-heartpump", action="store_true", help="run the mirror here first (one thread)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--beats", type=float, default=2.0, help="beats of both runs (default 2)")
    return p


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        if argv[:1] == ["combine"]:
            q = argparse.ArgumentParser(prog="python -m analysis.peers.ciona_compare combine")
            q.add_argument("json", nargs="+")
            q.add_argument("--out")
            a = q.parse_args(argv[1:])
            return combine(a.json, a.out)
        if argv[:1] == ["study"]:
            from analysis.peers.ciona_study import study
            q = argparse.ArgumentParser(prog="python -m analysis.peers.ciona_compare study")
            q.add_argument("--n", type=int, required=True)
            q.add_argument("--run", action="append", required=True, help="D:LABEL=PATH (analysis/peers/ciona_study.py)")
            q.add_argument("--out", required=True)
            a = q.parse_args(argv[1:])
            os.makedirs(a.out, exist_ok=True)
            print(study(a.run, a.n, a.out))
            return 0
        if argv[:1] == ["startup"]:
            from analysis.peers.ciona_startup import startup
            q = argparse.ArgumentParser(prog="python -m analysis.peers.ciona_compare startup")
            q.add_argument("--run", action="append", required=True, help="N:LABEL=PATH (analysis/peers/ciona_startup.py)")
            q.add_argument("--window", type=float, default=0.1, help="the first beats compared (default 0.1)")
            q.add_argument("--out", required=True)
            a = q.parse_args(argv[1:])
            print(startup(a.run, a.window, a.out))
            return 0
        if argv[:1] == ["calibrate"]:
            from analysis.peers.ciona_study import calibrate
            q = argparse.ArgumentParser(prog="python -m analysis.peers.ciona_compare calibrate")
            q.add_argument("runs", nargs="+", help="heartpump mirror runs (with the FHN potential v)")
            print(calibrate(q.parse_args(argv[1:]).runs))
            return 0
        if argv[:1] == ["mirror"]:
            q = argparse.ArgumentParser(prog="python -m analysis.peers.ciona_compare mirror")
            q.add_argument("--n", type=int, required=True)
            q.add_argument("--beats", type=float, default=2.0)
            q.add_argument("--D", type=float, default=cm.D_FHN, help="FHN diffusivity (the C's DFH; default 100)")
            q.add_argument("--variant", choices=list(cm.VARIANTS),
                           help="mirror one more difference of the C code (ciona_model.VARIANTS)")
            q.add_argument("--frames-per-beat", type=int, default=cm.STEPS_PER_BEAT // FRAME_STEPS,
                           help="fields and markers this many times a beat (default 50, the C's with the edit; "
                                "it must divide the C's 131250 steps a beat)")
            g = q.add_mutually_exclusive_group()
            g.add_argument("--offset", type=float, nargs=2, default=(0.0, 0.0), metavar=("OX", "OY"),
                           help="the walls shifted against the grid by this many cells (grid.offset; default 0 0)")
            g.add_argument("--c-grid", action="store_true",
                           help="the walls on the C's own sub-grid position (ciona_model.c_grid_offset)")
            q.add_argument("--out", required=True)
            a = q.parse_args(argv[1:])
            fs = frame_steps(a.frames_per_beat)
            cfg = cm.mirror_config(a.n, a.beats, fs, a.variant, a.D)
            off = cm.c_grid_offset(a.n) if a.c_grid else [float(o) for o in a.offset]
            if any(off):
                cfg["grid"]["offset"] = off
            import yaml
            with open(a.out, "w") as fh:
                yaml.safe_dump(cfg, fh, sort_keys=False)
            return 0
        args = parser().parse_args(argv)
        if not (args.c_dir or args.heartpump_run or args.run_heartpump):
            raise BadInput("nothing to compare: give --c-dir and/or --heartpump-run / --run-heartpump")
        return compare(args)
    except BadInput as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
