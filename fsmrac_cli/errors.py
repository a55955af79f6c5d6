"""Exception hierarchy. The CLI maps these to exit codes (2 = bad input)."""

from __future__ import annotations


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

