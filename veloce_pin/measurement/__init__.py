"""Measurements: the log schema with its readers and writers, filtering and derivatives on time stamps."""
