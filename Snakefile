# heartpump: Battista & Miller valveless-pumping study. Wiring only; logic lives in workflow/ and analysis/.
# A study config is a whole study: `--configfile config/X.yaml` replaces the default study, never merges onto it.
if not workflow.config_settings.configfiles:

    configfile: f"{workflow.basedir}/config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/verify.smk"
include: "workflow/rules/reduce.smk"
include: "workflow/rules/electro.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/regime.smk"
include: "workflow/rules/resolved.smk"


# `snakemake --report results/report.html`: its front page (outputs marked report(): workflow/rules/*.smk)
report: "workflow/report/workflow.rst"


rule all:
    input:
        "results/tables/mean_velocity.csv",
        "results/tables/combined.nc",
        FIGURES,
        "results/report.md",
        existing_movies,
