"""Built-in view utilities (kind ``view_utility``, thesis chapter 6)."""
