"""heartpump analysis: sweep grids, reductions of run NetCDFs to tables, figures and the report."""
