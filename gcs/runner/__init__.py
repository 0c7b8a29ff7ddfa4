"""Running missions: the per-cycle logic shared by ``sim`` and ``fly`` (``cycle``),
logs (``recorder``), metrics, plots, safety monitor, and the in-process closed
loop of ``cooplift sim`` (``sim``, ``simulate``)."""
