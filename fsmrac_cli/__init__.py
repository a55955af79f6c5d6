"""fsmrac: Fourier-series-based MRAC experiment tool for a delta wing in roll."""

__version__ = "0.1.0"
