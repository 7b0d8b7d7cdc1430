"""Runs -> tables: the tidy results table with its error columns, the bifurcation map, markdown rendering."""
