"""Example third-party plugin package for mantra."""
