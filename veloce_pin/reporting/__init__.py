"""Reporting: ``veloce-pin reproduce`` (the paper's tables and figures) and the audit of (7) against the full chain."""
