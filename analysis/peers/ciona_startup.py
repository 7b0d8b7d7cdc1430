"""The start-up of both codes across grid sizes: is the passive neck's difference a grid effect that converges?

    python -m analysis.peers.ciona_compare startup --window 0.1 --run N:LABEL=PATH [--run ...] --out OUTDIR

At D = 10 and 30 the two codes' walls differ most in the first frames (solver/README.md, "Side by side with the C
code"): the pacemaker's sudden contraction displaces the fluid and necks the far wall, heartpump's deeper and
elsewhere. The neck is 0.2 cells deep at N = 128, so the question is whether it shrinks as the grid is refined.
Each `--run` is one run of one code (LABEL `C`: a C run directory; `mirror` or a variant's name: a heartpump
mirror run) at grid size N, all over the same first `--window` beats (frames with t·f <= window; a run that
covers less is refused). Every run is measured by the functions of analysis/peers/ciona_measures.py on its
frames in the window: the passive neck (smallest gap/d away from the contraction, with station and time), the
0.9 d and deep-occlusion fronts' reach, and the peak occlusion. Writes OUTDIR/ciona_startup.md and .json: one
row per run, and per N the mirror − C differences with, where three or more N give same-signed differences,
the order at which they shrink (ln of successive ratios over ln of the grid ratio)."""
import dataclasses
import json
import math
import os

import numpy as np

from analysis.peers.ciona_measures import GAP_DEEP, GAP_FRONT, measures
from analysis.peers.ciona_read import BadInput, read_c, read_heartpump
from analysis.peers.ciona_study import C, MIRROR, ORDER

TOL = 1e-6          # beats: a frame a summed clock puts a round-off past the window's end still belongs to it
KEYS = ("neck_gap", "neck_s", "neck_t", "front_gap_reach", "front_deep_reach", "peak_occlusion")


def parse_entry(text):
    """'N:LABEL=PATH' -> (N, LABEL, PATH); BadInput naming the entry when it is not of that form."""
    try:
        head, path = text.split("=", 1)
        n, label = head.split(":", 1)
        N = int(n)
    except ValueError:
        raise BadInput(f"--run {text!r}: expected N:LABEL=PATH (for example 192:C=c_n192_D10_b0.1)") from None
    if label not in ORDER:
        raise BadInput(f"--run {text!r}: label {label!r} is not one of {', '.join(ORDER)}")
    if N < 16:
        raise BadInput(f"--run {text!r}: grid size N = {N}; expected N >= 16")
    return N, label, path


def window(fr, beats):
    """The Frames of fr with t·f <= beats (BadInput when its last frame ends more than one frame short of it)."""
    tb = fr.t * fr.f
    spacing = float(np.median(np.diff(tb))) if tb.size > 1 else math.inf
    if tb.size == 0 or tb[-1] < beats - spacing - TOL:
        last = tb[-1] if tb.size else float("nan")
        raise BadInput(f"{fr.code} run: last frame at {last:.4f} beats, short of the window's {beats:g}")
    keep = tb <= beats + TOL
    cut = dataclasses.replace(fr, t=fr.t[keep], along=fr.along[keep], outer=fr.outer[keep], inner=fr.inner[keep],
                              flex_outer=fr.flex_outer[keep], flex_inner=fr.flex_inner[keep])
    cut.notes = list(fr.notes)
    if getattr(fr, "fhn", None) is not None:
        ct, st, v = fr.fhn
        k = ct * fr.f <= beats + TOL
        cut.fhn = (ct[k], st, v[k])
    return cut


def measure_window(label, path, n, beats):
    """The window's measures of one run (a dict: KEYS, frames, frames_per_beat, window)."""
    fr = read_c(path, n, beats) if label == C else read_heartpump(path)
    w = window(fr, beats)
    m = measures(w, 0)
    tb = w.t * w.f
    m = {k: m[k] for k in KEYS}
    m.update(frames=int(tb.size), frames_per_beat=float(1 / np.median(np.diff(tb))) if tb.size > 1 else math.nan,
             window=beats, path=path, label=label, N=n)
    return m


def orders(ns, diffs):
    """Observed orders of successive differences: p_i = ln(Δ_i/Δ_{i+1}) / ln(N_{i+1}/N_i) where both are finite,
    non-zero and of one sign (else nan). ns ascending."""
    out = []
    for (n1, d1), (n2, d2) in zip(zip(ns, diffs), zip(ns[1:], diffs[1:])):
        ok = all(map(math.isfinite, (d1, d2))) and d1 * d2 > 0
        out.append(math.log(d1 / d2) / math.log(n2 / n1) if ok else math.nan)
    return out


def _f(x, fmt):
    return "—" if x is None or not math.isfinite(x) else fmt.format(x)


def markdown(rows, beats):
    """rows: {N: {label: window measures}} -> the start-up Markdown."""
    out = [f"# The start-up of both codes, the first {beats:g} beat, per grid size", "",
           f"| N | run | frames per beat | passive neck gap/d | at s | at t (beats) | gap < {GAP_FRONT:g} d reach | "
           f"gap < {GAP_DEEP:g} d reach | peak occlusion |", "|---|---|---|---|---|---|---|---|---|"]
    for n in sorted(rows):
        for lab in [x for x in ORDER if x in rows[n]]:
            m = rows[n][lab]
            out.append(f"| {n} | {lab} | {_f(m['frames_per_beat'], '{:.0f}')} | {_f(m['neck_gap'], '{:.3f}')} | "
                       f"{_f(m['neck_s'], '{:.2f}')} | {_f(m['neck_t'], '{:.3f}')} | "
                       f"{_f(m['front_gap_reach'], '{:.3f}')} | {_f(m['front_deep_reach'], '{:.3f}')} | "
                       f"{_f(m['peak_occlusion'], '{:.3f}')} |")
    both = [n for n in sorted(rows) if C in rows[n] and MIRROR in rows[n]]
    diffs = {k: [rows[n][MIRROR][k] - rows[n][C][k] for n in both] for k in KEYS}
    out += ["", "Mirror − C per grid size (order: at which the difference shrinks between successive N):", "",
            "| N | neck gap/d | neck s | neck t (beats) | 0.9 d reach | deep reach | peak occlusion |",
            "|---|---|---|---|---|---|---|"]
    for i, n in enumerate(both):
        out.append(f"| {n} | " + " | ".join(_f(diffs[k][i], "{:+.3f}") for k in KEYS) + " |")
    for i, p in enumerate(orders(both, diffs["neck_gap"]) if len(both) > 1 else []):
        out.append(f"| order {both[i]}→{both[i + 1]} | {_f(p, '{:.2f}')} | | | | | |")
    return "\n".join(out) + "\n", {"N": both, **diffs}


def startup(run_args, beats, out_dir):
    """Measure every --run over the window, write ciona_startup.md/.json; returns the Markdown."""
    if not beats > 0:
        raise BadInput(f"--window {beats!r}: expected a number of beats > 0")
    rows = {}
    for text in run_args:
        n, label, path = parse_entry(text)
        if label in rows.get(n, {}):
            raise BadInput(f"--run {text!r}: a second {label} run at N = {n}")
        rows.setdefault(n, {})[label] = measure_window(label, path, n, beats)
    text, diffs = markdown(rows, beats)
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "ciona_startup.md"), "w") as fh:
        fh.write(text)
    with open(os.path.join(out_dir, "ciona_startup.json"), "w") as fh:
        json.dump({"runs": {str(n): r for n, r in rows.items()}, "mirror_minus_c": diffs}, fh, indent=1)
    return text
