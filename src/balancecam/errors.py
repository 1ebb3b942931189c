"""Exceptions that the command line turns into a one-line message and exit code 2; warnings."""

import sys


class UserError(ValueError):
    """Bad input from the user: a problem file, an option, a data file.

    The message is one line that names the offending key or value and what is
    allowed. The CLI prints it without a traceback and exits with status 2.
    """


class ProblemError(UserError):
    """A problem file that does not validate; the message starts with the key path."""

    def __init__(self, path: str, message: str):
        self.path = path
        super().__init__(f"{path}: {message}" if path else message)


class ExportCheckError(UserError):
    """A written cut file that does not read back as written (the run fails, nothing is kept)."""


def warn(message: str) -> None:
    """A plausibility warning: one line on stderr, the run goes on."""
    print(f"balancecam: warning: {message}", file=sys.stderr)
