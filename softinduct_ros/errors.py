"""Project-wide error base classes.

Each subpackage keeps its own ``errors.py`` whose exceptions subclass :class:`SoftinductError`
and the matching builtin, so callers can catch either. The CLI turns any
:class:`SoftinductError` into one ``ERROR: ...`` line and exit status 1.
"""

__all__ = ["ConfigurationError", "InputFileError", "SoftinductError"]


class SoftinductError(Exception):
    """Base of every error softinduct raises on purpose."""


class ConfigurationError(SoftinductError, ValueError):
    """A parameter, option or configuration value is invalid; the message names it and its limit."""


class InputFileError(SoftinductError, OSError):
    """A file given by the user is missing, unreadable or malformed; the message names the file."""
