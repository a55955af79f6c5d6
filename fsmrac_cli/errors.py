"""Exception hierarchy. The CLI maps these to exit codes (2 = bad input)."""

from __future__ import annotations

import reprlib
from typing import Any

#: characters of a value quoted in a message
MAX_SHOWN = 80

_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxdict, _SHORT.maxlist, _SHORT.maxtuple = 3, 6, 6, 6
_SHORT.maxstring, _SHORT.maxother, _SHORT.maxlong = MAX_SHOWN, MAX_SHOWN, MAX_SHOWN


def short(value: Any) -> str:
    """``repr(value)`` cut to about :data:`MAX_SHOWN` characters (bounded work for any value):
    how every message quotes a value it was given."""
    text = _SHORT.repr(value)
    return text if len(text) <= 2 * MAX_SHOWN else text[: 2 * MAX_SHOWN] + "..."


#: characters of a file name a message shows whole (the system's PATH_MAX): a user copies it from the
#: message, so a path is cut only where no file could have it
MAX_PATH_SHOWN = 4096


def shown_path(path: Any) -> str:
    """A file name as a message shows it: whole (non-printable characters escaped) up to
    :data:`MAX_PATH_SHOWN` characters, else cut as :func:`short` cuts a value."""
    text = repr(str(path))[1:-1]
    return text if len(text) <= MAX_PATH_SHOWN else short(str(path))[1:-1]


class FsmracError(Exception):
    """Base class of every error the tool raises on purpose."""


class ConfigError(FsmracError, ValueError):
    """A scenario file or override is malformed or out of range (exit code 2).

    Parameters
    ----------
    message
        One paragraph naming the file, the field path, the value and the fix.
    """


class UnknownComponentError(ConfigError, KeyError):
    """A component name that no registry knows."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class OutputError(FsmracError, OSError):
    """An output location that cannot be written (exit code 2)."""

