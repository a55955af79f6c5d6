"""Studies beyond the thesis (``fsmrac study ...``)."""
