"""The paper's claims as rules over the tables, at both tiers; results/report.md and the README block."""
