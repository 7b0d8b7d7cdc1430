"""The error of a number: N and dt refinement, the grid-convergence index, each mean's resolution error, and the
stability limits of stiff and extreme cases."""
