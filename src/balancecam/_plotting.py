"""Matplotlib on the file backend, imported on first use.

matplotlib is heavy (about half a second to import) and only the commands
that write plots need it, so it is the one dependency the package imports
lazily: :func:`pyplot` here, and the PDF and artist classes the workshop
drawing and the cam plot take from it (each such import is commented).
"""

from __future__ import annotations


def pyplot():
    """``matplotlib.pyplot`` with the non-interactive Agg backend (plots are written to files)."""
    import matplotlib  # lazy: heavy, only plotting needs it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: heavy, only plotting needs it

    return plt
