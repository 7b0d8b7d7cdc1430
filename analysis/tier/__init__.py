"""The resolved tier's numbers: a resolved value and its error per point from the point's own grid ladder."""
