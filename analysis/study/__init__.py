"""The plan: what a study config asks for (its schema, sweep points, the resolved tier's runs), their solver
configs, their cost and the budget of a target, and config/README.md."""
