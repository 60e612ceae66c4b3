"""Interactive 3-D viewer in the browser (viser)."""
