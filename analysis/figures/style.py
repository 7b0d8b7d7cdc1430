"""Shared figure helpers."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

USTAR = r"$U^* = \bar U/(d f)$ (tube diameters per beat)"
TSTAR = r"$t^* = t f$ (beats)"
FLAGGED = "--"   # line style of a run flagged as not periodic or unresolved


def save(fig, outputs):
    for out in outputs:
        os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
        fig.savefig(out, dpi=150)
    plt.close(fig)


def subplots(*args, **kw):
    return plt.subplots(*args, **kw)
