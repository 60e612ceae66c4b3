"""Code the forward-model plugins share (thesis chapter 3): the batched mixture density
network behind ``mdn`` and ``emdn``, device resolution, numeric helpers.

Shared code of a kind lives here, below the plugins, so one plugin never imports another
(DESIGN: plugins reach each other only through the registry)."""
