# Opt-in SLURM profile (needs `pip install -e .[slurm]`):
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml --jobs 200
executor: slurm
jobs: 200
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  slurm_partition: "standard"
  runtime: 60
  mem_mb: 2000
  cpus_per_task: 1
# bundle many short sweep runs into one allocation
group-components:
  - "simulate=4"
  - "stability=20"
set-resources:
  reduce: {runtime: 20, mem_mb: 8000}
  convergence_run: {mem_mb: 8000}
