"""Reporting: ``veloce-pin reproduce`` (the paper's tables and figures) and the audit of model (7) against the full closed chain."""
