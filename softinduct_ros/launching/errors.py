"""Errors of the launcher: bad launch files, unknown packages or executables, process failures."""

from softinduct_ros.errors import ConfigurationError, InputFileError, SoftinductError

__all__ = [
    "ExecutableNotFoundError",
    "LaunchError",
    "LaunchFileError",
    "PackageNotFoundError",
    "SubstitutionError",
    "SupervisorError",
]


class LaunchError(SoftinductError):
    """Base of every launcher error."""


class LaunchFileError(LaunchError, InputFileError):
    """A launch file is missing or invalid; the message starts with ``FILE:LINE:``."""


class SubstitutionError(LaunchError, ConfigurationError):
    """A ``$(...)`` substitution is malformed, unknown or cannot be resolved."""


class PackageNotFoundError(LaunchError, LookupError):
    """No ament prefix (nor editable install) provides the package; the message lists the search."""


class ExecutableNotFoundError(LaunchError, FileNotFoundError):
    """The package has no such executable; the message lists what was searched."""


class SupervisorError(LaunchError, ConfigurationError):
    """The processes to supervise are inconsistent (e.g. a program that is not executable)."""
