"""One module per figure; each reads run NetCDFs or the table and writes PNG + PDF."""
