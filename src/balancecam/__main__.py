"""``python -m balancecam`` and the ``balancecam`` command (its entry point is :func:`main` here).

The SIGINT handler (:mod:`balancecam.interrupt`) goes in before the command
line is imported: numpy, scipy and CasADi take most of a second to load, and
a Ctrl-C then ends the run with exit 130 like one later on. In a worker
process (a spawned child imports this module too) nothing is installed.
"""

import sys

from . import interrupt

_mp = sys.modules.get("multiprocessing")   # loaded in a spawned child before it imports this; not here
if _mp is None or _mp.parent_process() is None:
    interrupt.install()
try:
    from .cli import main
except (KeyboardInterrupt, ImportError):  # a Ctrl-C while they load (pybind11 turns it into an ImportError)
    if not interrupt.requested():
        raise
    print("balancecam: interrupted", file=sys.stderr)
    sys.exit(130)

__all__ = ["main"]

if __name__ == "__main__":
    sys.exit(main())
