"""The ``balancecam`` command: a thin layer over the Python API.

Each sub-command lives in its own module under :mod:`balancecam.commands` and
exposes ``register(subparsers)``; this module discovers them, so adding a
command never touches this file. User errors (:class:`~balancecam.errors.UserError`,
a bad option, an unreadable file, a full disk) print one line to stderr and
exit with status 2, without a traceback. Ctrl-C stops the run wherever it is
(inside IPOPT too, see :mod:`balancecam.interrupt`), kills its worker
processes, leaves ``--out`` as it was and exits with status 130.

Every option declared ``type=float`` accepts finite numbers only (NaN and
infinity are refused here, for every command); every command with ``--out``
also gets ``--force`` (see :mod:`balancecam.output` for the output contract).
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import pkgutil
import signal
import sys
import threading

from . import __version__, commands, interrupt, output
from .errors import UserError


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line: ``balancecam <cmd>: error: <what>``."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def finite_float(text: str) -> float:
    """``type=`` for a float option: a finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed; give a finite number")
    return v


def _command_modules():
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            yield importlib.import_module(f"{commands.__name__}.{info.name}")


#: Metavars of the positional arguments, the same for the same thing in every command.
POSITIONAL_METAVARS = {"problem": "PROBLEM.toml", "design": "DESIGN_DIR", "design_dir": "DESIGN_DIR"}


def _harden(sub: argparse.ArgumentParser) -> None:
    """Finite floats for every float option; ``--out DIR`` and ``--force`` next to it; one metavar per thing."""
    has_out = False
    for action in sub._actions:
        if action.type is float:
            action.type = finite_float
        if "--out" in action.option_strings:
            action.metavar = "DIR"
        if not action.option_strings and action.dest in POSITIONAL_METAVARS:
            action.metavar = POSITIONAL_METAVARS[action.dest]
        has_out = has_out or "--out" in action.option_strings
    if has_out and not any("--force" in a.option_strings for a in sub._actions):
        sub.add_argument("--force", action="store_true",
                         help="replace --out even if it is not a balancecam result folder (its files are lost)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="balancecam",
        description="Design passive balancing cam mechanisms for reciprocating engines.")
    parser.add_argument("--version", action="version", version=f"balancecam {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True, parser_class=_Parser)
    for mod in _command_modules():
        mod.register(sub)
    for p in sub.choices.values():
        _harden(p)
    return parser


def _inputs(parser: argparse.ArgumentParser, args) -> list[str]:
    """Positional arguments of the chosen command that name existing files or folders."""
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    found = []
    for action in subs.choices[args.command]._actions:
        if action.option_strings and action.dest != "compare":
            continue
        v = getattr(args, action.dest, None)
        for x in (v if isinstance(v, list) else [v]):
            if isinstance(x, str) and os.path.exists(x):
                found.append(x)
    return found


def _swapped(args) -> None:
    """Refuse a problem file where a design folder is expected and the other way round (one line, exit 2)."""
    problem = getattr(args, "problem", None)
    design = getattr(args, "design_dir", None) or getattr(args, "design", None)
    if isinstance(problem, str) and os.path.isdir(problem):
        hint = (" (it holds design.json: a design folder)" if os.path.isfile(os.path.join(problem, "design.json"))
                else "")
        order = " Did you swap the arguments?" if isinstance(design, str) and os.path.isfile(design) else ""
        raise UserError(f"PROBLEM.toml: {problem} is a folder{hint}; give the problem's .toml file.{order}")
    if isinstance(design, str) and os.path.isfile(design):
        kind = "a problem file" if design.lower().endswith(".toml") else "a file"
        order = (" Did you swap the arguments? (DESIGN_DIR comes first)"
                 if isinstance(problem, str) and os.path.isdir(problem) else "")
        raise UserError(f"DESIGN_DIR: {design} is {kind}; give the folder a design was written to "
                        f"(design.json inside).{order}")


def _empty_out(args) -> None:
    """``--out ''`` is a mistake, not a request for the default folder."""
    out = getattr(args, "out", None)
    if out is not None and not str(out).strip():
        raise UserError("--out: empty path; name a folder (or leave --out out for the default)")


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    interrupt.install()
    try:
        return _run(argv)
    except KeyboardInterrupt:  # while the commands were imported or the arguments parsed
        return _interrupted()
    except Exception:
        if interrupt.requested():  # a Ctrl-C a library's import turned into its own error (pybind11: ImportError)
            return _interrupted()
        raise
    finally:
        interrupt.uninstall()
        if argv is None and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # the program's end: a late Ctrl-C changes nothing


def _interrupted(command: str | None = None) -> int:
    """Say the run was interrupted (under ``command`` once it is known) and return exit status 130."""
    print(f"balancecam{' ' + command if command else ''}: interrupted", file=sys.stderr)
    return 130


def _run(argv) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    output.configure(command=args.command, force=getattr(args, "force", False), inputs=_inputs(parser, args),
                     argv=list(sys.argv[1:] if argv is None else argv))
    try:
        _empty_out(args)
        _swapped(args)
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return _interrupted(args.command)
    except Exception as exc:
        if interrupt.requested():  # a library turned the Ctrl-C into its own error (pybind11: ImportError)
            return _interrupted(args.command)
        rc = _error(args.command, exc)
        if rc is None:
            raise
        return rc
    finally:
        output.configure()


def _error(command: str, exc: Exception) -> int | None:
    """Print the one line of an error a command raised and return its exit status (None: a programming error)."""
    if isinstance(exc, UserError):
        line, rc = str(exc), 2
    elif isinstance(exc, OSError):  # an input that cannot be read (permissions, a folder given for a file, ...)
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        line, rc = f"{where}{exc.strerror or exc}", 2
    elif isinstance(exc, MemoryError):
        line, rc = "out of memory; reduce the table size, nodes or resolution", 1
    elif isinstance(exc, RecursionError):  # a reader's nesting limit (5000 nested arrays in a TOML or JSON file)
        line, rc = ("an input is nested too deeply to be read (thousands of nested arrays or tables); "
                    "check the files given"), 2
    else:
        return None
    print(f"balancecam {command}: error: {line}", file=sys.stderr)
    return rc


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
