"""Logging set-up shared by the CLI and the workflow adapters."""
import logging
import sys


def setup_logging(logfile=None, console=True):
    """INFO lines with a timestamp to stderr (unless console=False) and to `logfile` when given."""
    handlers = [logging.StreamHandler(sys.stderr)] if console else []
    if logfile:
        handlers.append(logging.FileHandler(logfile))
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s", handlers=handlers,
                        force=True)
