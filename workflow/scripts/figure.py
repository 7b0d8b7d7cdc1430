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
elif name in ("ustar_time", "ustar_diff"):
    from analysis.figures import ustar_time
    key, what = ("scene_womersley", f"D = {float(wc.D):g}") if name == "ustar_time" else \
        ("scene_D", f"Wo = {float(wc.Wo):g}")
    ustar_time.plot(inp, key, f"{what}: U* at the top cross-section", out, snakemake.params.beats,
                    snakemake.params.inset_beat)
elif name == "mean_ustar":
    from analysis.figures import mean_ustar
    if wc.axis == "stiffness":
        mean_ustar.vs_stiffness(snakemake.input.table, snakemake.params.stiffness_Wo, out)
    else:
        mean_ustar.vs_wo(snakemake.input.table, out)
elif name == "pump":
    from analysis.figures import pump
    pump.schematic(inp, list(snakemake.output.schematic))
    pump.flow(inp, list(snakemake.output.flow))
else:
    raise ValueError(f"unknown figure {name!r}")
logging.info("wrote %s", out)
