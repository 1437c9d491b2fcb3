"""Reproductions of the dissertation's experiments, with reports and plots."""
