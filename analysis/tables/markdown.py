"""Markdown rendering of tables, shared by every section of the report."""


def md_table(df, cols, floatfmt=".4g"):
    """The columns of `df` that exist, as a markdown table."""
    return df[[c for c in cols if c in df]].to_markdown(index=False, floatfmt=floatfmt)
