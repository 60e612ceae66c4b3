"""Built-in mantra plugins, registered through the ``mantra.plugins`` entry points."""
