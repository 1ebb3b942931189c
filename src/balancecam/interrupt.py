"""Ctrl-C stops a run, wherever it is: in Python, inside IPOPT, or waiting for worker processes.

CasADi checks for signals while IPOPT iterates and turns a ``KeyboardInterrupt``
into a C++ ``KeyboardInterruptException``, which IPOPT reports as the status
``NonIpopt_Exception_Thrown``: the Python caller sees a failed solve, not an
interrupt, and goes on (a cold start, the next spring candidate) and finally
writes its result. :func:`install` (called by the command line for the length
of one run) puts a SIGINT handler in place that

1. records the request (:func:`requested`, :func:`raise_if_requested`; the
   output contract checks it before it puts a result in place),
2. kills the run's worker processes (:func:`stop_workers`; the workers
   themselves ignore SIGINT, see :func:`worker_init`, so a Ctrl-C at the
   terminal, which reaches the whole process group, never prints their
   tracebacks),
3. raises ``KeyboardInterrupt`` (which aborts IPOPT through CasADi's own
   check) and arms a profile hook that raises it again where CasADi's Python
   wrapper returns to its caller (:func:`_hook`), so the interrupt reaches
   the caller instead of a failed solve's fallback.

A Ctrl-C that lands in a finalizer (a ``__del__`` or a weakref callback,
where Python prints the exception and goes on; see :func:`_unraisable`) or
in code compiled from a string (``exec``/``eval`` of a ``str``, which scipy
and numpy.f2py run while they load) is raised by the profile hook once that
code has returned. In string code because CPython marks a
``KeyboardInterrupt`` that leaves it as unhandled, and a program that then
ends by returning (``python -m balancecam`` does) kills itself by SIGINT at
exit (a status of -2, not the 130 it returned).

The entry point (:mod:`balancecam.__main__`) installs the handler before it
imports the command line. Before that, in the interpreter's own start (about
0.04 s), Python's handler is in place: the run ends with a traceback and
nothing written, or, should the Ctrl-C land in a finalizer there (seen once
in about 180 Ctrl-Cs sent while that window was 0.1 s), it goes on as if
there had been none.

:func:`deferred` holds SIGINT back for the few system calls that put a result
in place, so a Ctrl-C never lands between them; after them (:func:`committed`)
a Ctrl-C is dropped: the run is done but for printing, and exiting 130 with a
new ``--out`` in place would say the opposite.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

_STATE = {"installed": False, "previous": None, "requested": False, "held": None, "pid": None, "committed": False,
          "pending": False, "unraisable": None}


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def install() -> None:
    """Use :func:`_handler` for SIGINT until :func:`uninstall` (main thread only; otherwise nothing)."""
    if not _main_thread() or _STATE["installed"]:
        return
    _STATE.update(installed=True, previous=signal.getsignal(signal.SIGINT), requested=False, pid=os.getpid(),
                  unraisable=sys.unraisablehook)
    signal.signal(signal.SIGINT, _handler)
    sys.unraisablehook = _unraisable


def uninstall() -> None:
    """Restore the SIGINT handler that :func:`install` replaced and forget any request."""
    if _STATE["installed"] and _main_thread():
        signal.signal(signal.SIGINT, _STATE["previous"] or signal.default_int_handler)
        if sys.getprofile() is _hook:
            sys.setprofile(None)
        if sys.unraisablehook is _unraisable:
            sys.unraisablehook = _STATE["unraisable"] or sys.__unraisablehook__
    _STATE.update(installed=False, previous=None, requested=False, held=None, committed=False, pending=False,
                  unraisable=None)


def requested() -> bool:
    """True once SIGINT arrived during this run (even if a library swallowed the exception)."""
    return bool(_STATE["requested"])


def raise_if_requested() -> None:
    """``KeyboardInterrupt`` if SIGINT arrived during this run."""
    if _STATE["requested"]:
        raise KeyboardInterrupt


def stop_workers() -> None:
    """Kill this process's live ``multiprocessing`` children (the run's worker pool)."""
    mp = sys.modules.get("multiprocessing")  # not imported: no workers (and no import inside a signal handler)
    if mp is None or _STATE["pid"] not in (None, os.getpid()):
        return
    for child in mp.active_children():
        with contextlib.suppress(OSError, ValueError, AttributeError):
            child.kill()


def worker_init() -> None:
    """Initializer of worker processes: ignore SIGINT (the parent stops them)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _in_casadi(frame, event, arg) -> bool:
    if event == "return":
        return str(frame.f_globals.get("__name__", "")).startswith("casadi")
    return event == "c_return" and str(getattr(arg, "__module__", "")).startswith("casadi")


def _in_string_code(frame) -> bool:
    """True while code compiled from a string (``exec``/``eval`` of a ``str``) is on the stack.

    The outermost frame does not count: ``python -c`` runs the program itself so.
    """
    while frame is not None:
        if frame.f_code.co_filename == "<string>" and frame.f_back is not None:
            return True
        frame = frame.f_back
    return False


def _unraisable(unraisable) -> None:
    """``sys.unraisablehook`` for the run: the handler's ``KeyboardInterrupt`` raised inside a finalizer.

    A signal handler runs wherever the interpreter is, a ``__del__`` or a
    weakref callback too (importlib's module locks have one, so any import
    is such a place); Python prints an exception raised there and goes on.
    The interrupt is raised instead by the profile hook at the next event.
    Anything else goes to the hook that was there before.
    """
    if isinstance(unraisable.exc_value, KeyboardInterrupt) and _STATE["requested"]:
        _STATE["pending"] = True
        sys.setprofile(_hook)
        return
    (_STATE["unraisable"] or sys.__unraisablehook__)(unraisable)


def _hook(frame, event, arg):
    """Profile hook armed by the handler: ``KeyboardInterrupt`` where CasADi returns to its caller.

    CasADi swallows the interrupt inside its C++ call; the first return from
    one of its Python wrappers (or a later call into it) after the handler is
    where the caller would go on as if a solve had merely failed. An interrupt
    the handler held back in string code (see the module notes) is raised at
    the first event outside it. CPython removes a profile hook that raises, so
    it fires once.
    """
    if _STATE["pending"]:
        if frame.f_globals.get("__name__") == __name__ or _in_string_code(frame):  # not in the handlers themselves
            return
        _STATE["pending"] = False
        raise KeyboardInterrupt
    if _in_casadi(frame, event, arg):
        raise KeyboardInterrupt


def committed() -> None:
    """The run's result is in place: a SIGINT from now on is dropped (what is left is printing it).

    The output contract calls it after the swap; every command writes its
    folder last. :func:`uncommitted` (the next :func:`~balancecam.output.result_dir`)
    undoes it.
    """
    if _STATE["installed"]:
        _STATE["committed"] = True


def uncommitted() -> None:
    """A new result is being written: SIGINT stops the run again."""
    _STATE["committed"] = False


def _handler(signum, frame):
    if _STATE["held"] is not None:  # inside :func:`deferred`
        _STATE["held"].append(signum)
        return
    if _STATE["committed"]:
        return
    _STATE["requested"] = True
    stop_workers()
    sys.setprofile(_hook)
    if _in_string_code(frame):  # raised by the hook once that code has returned
        _STATE["pending"] = True
        return
    raise KeyboardInterrupt


@contextlib.contextmanager
def deferred():
    """Hold SIGINT back for the block (main thread with :func:`install`'s handler; otherwise nothing).

    Yields the list of signals that arrived meanwhile; they are dropped: the
    block is the last step of a run (a result put in place), so the run ends
    as it would have a moment later.
    """
    if not (_STATE["installed"] and _main_thread() and signal.getsignal(signal.SIGINT) is _handler):
        yield []
        return
    held = []
    _STATE["held"] = held
    try:
        yield held
    finally:
        _STATE["held"] = None
