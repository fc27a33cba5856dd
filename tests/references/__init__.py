"""Test-side reference models, written independently of the package (each cites its source)."""
