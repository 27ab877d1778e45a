"""Figures of the paper and beside it (issue #5)."""
