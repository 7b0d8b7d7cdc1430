"""Snakemake adapter: draw one figure (params.figure) from its inputs into its PNG + PDF outputs."""
import logging

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
name, out, inp, wc = snakemake.params.figure, list(snakemake.output), list(snakemake.input), snakemake.wildcards

if name == "fhn_waves":
    from analysis.figures import fhn_waves
    fhn_waves.plot(inp, out)
elif name == "geometry":
    from solver.config import resolve
    from solver.draw import draw
    cfg = resolve(snakemake.params.solver)
    for o in out:
        draw(cfg, o)
elif name == "ustar_time":
    from analysis.figures import ustar_time
    ustar_time.plot(inp, "scene_womersley", f"D = {float(wc.D):g}: U* at the top cross-section", out,
                    snakemake.params.beats)
elif name == "ustar_diff":
    from analysis.figures import ustar_time
    ustar_time.plot(inp, "scene_D", f"Wo = {float(wc.Wo):g}: U* at the top cross-section", out,
                    snakemake.params.beats)
elif name == "mean_ustar":
    from analysis.figures import mean_ustar
    n0 = snakemake.params.n_default
    conv = list(snakemake.input.convergence)
    errors = mean_ustar.resolution_errors(conv[0], n0) if conv else None
    if wc.axis == "stiffness":
        mean_ustar.vs_stiffness(snakemake.input.table, snakemake.params.stiffness_Wo, out, errors=errors, n_default=n0)
    else:
        mean_ustar.vs_wo(snakemake.input.table, out, errors=errors, n_default=n0)
else:
    raise ValueError(f"unknown figure {name!r}")
logging.info("wrote %s", out)
