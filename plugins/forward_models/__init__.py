"""Built-in forward models (kind ``forward_model``, thesis chapters 3 and 7)."""
