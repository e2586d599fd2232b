"""Find packages and their executables like ``ros2 run`` / ``ament_index`` do, plus the venv case.

A package is found in the first ament prefix (``AMENT_PREFIX_PATH``, then this interpreter's own
prefix, which the ROS wheels make an ament underlay) holding the marker
``share/ament_index/resource_index/packages/<pkg>``; its executables are ``<prefix>/lib/<pkg>/*``
and its share folder is ``<prefix>/share/<pkg>`` (a colcon install). A package not in any ament
prefix may still be an installed Python distribution of that name (``pip install -e .`` of this
repo): its executables are then its ``console_scripts`` entry points (the script next to
``sys.executable``, or the entry point run by this interpreter), and its share folder is the
source tree of an editable install (where ``config/`` and ``launch/`` live).
"""

from __future__ import annotations

import json
import os
import sys
import sysconfig
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from urllib.parse import unquote, urlparse

from softinduct_ros.launching.errors import (
    ExecutableNotFoundError,
    PackageNotFoundError,
)

__all__ = ["Executable", "PackageIndex"]

_MARKER_DIR = Path("share", "ament_index", "resource_index", "packages")


@dataclass(frozen=True)
class Executable:
    """A resolved executable.

    Attributes:
        package: the package it belongs to.
        name: its name within the package.
        command: the argv prefix that runs it (a path, or ``python -c ...`` for an entry point
            without an installed script).
        origin: where it was found (for messages and ``--print``).
    """

    package: str
    name: str
    command: tuple[str, ...]
    origin: str


def _is_executable_file(path: Path) -> bool:
    return path.is_file() and os.access(path, os.X_OK)


def _distribution(package: str) -> metadata.Distribution | None:
    """The installed distribution ``package``; an installer's record beats a stray ``*.egg-info``.

    (A source checkout on ``sys.path`` shows its build-time ``*.egg-info`` first, which has no
    ``direct_url.json`` and may list stale entry points.)
    """
    found = list(metadata.distributions(name=package))
    installed = [d for d in found if d.read_text("INSTALLER") is not None]
    return (installed or found or [None])[0]


def _editable_source(distribution: metadata.Distribution) -> Path | None:
    """The source folder of an editable (PEP 660) install, from its ``direct_url.json``."""
    text = distribution.read_text("direct_url.json")
    if not text:
        return None
    info = json.loads(text)
    url = urlparse(info.get("url", ""))
    if not info.get("dir_info", {}).get("editable") or url.scheme != "file":
        return None
    source = Path(unquote(url.path))
    return source if source.is_dir() else None


def _console_scripts(distribution: metadata.Distribution) -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in distribution.entry_points if ep.group == "console_scripts"}


def _entry_point_command(entry_point: metadata.EntryPoint) -> tuple[str, ...]:
    for folder in (Path(sys.executable).parent, Path(sysconfig.get_path("scripts"))):
        if _is_executable_file(folder / entry_point.name):
            return (str(folder / entry_point.name),)
    code = ("import sys; from importlib.metadata import EntryPoint; "
            f"sys.exit(EntryPoint({entry_point.name!r}, {entry_point.value!r}, 'console_scripts').load()())")
    return (sys.executable, "-c", code)


class PackageIndex:
    """Package and executable lookup over ament prefixes and installed Python distributions.

    Args:
        prefixes: ament prefixes in priority order.
        use_distributions: also consider Python distributions (console scripts, editable
            source trees) for packages no prefix has.
    """

    def __init__(self, prefixes: Sequence[Path], use_distributions: bool = True) -> None:
        self.prefixes = tuple(Path(p) for p in prefixes)
        self.use_distributions = use_distributions

    @classmethod
    def from_environment(cls, environ: Mapping[str, str] | None = None) -> PackageIndex:
        """Prefixes from ``AMENT_PREFIX_PATH`` followed by ``sys.prefix`` (the venv underlay)."""
        environ = os.environ if environ is None else environ
        prefixes = [Path(p) for p in environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
        if Path(sys.prefix) not in prefixes:
            prefixes.append(Path(sys.prefix))
        return cls(prefixes)

    def _ament_prefix(self, package: str) -> Path | None:
        for prefix in self.prefixes:
            if (prefix / _MARKER_DIR / package).is_file():
                return prefix
        return None

    def _python_distribution(self, package: str) -> metadata.Distribution | None:
        return _distribution(package) if self.use_distributions else None

    def _not_found(self, package: str) -> PackageNotFoundError:
        searched = ", ".join(str(p) for p in self.prefixes) or "none"
        extra = " nor an installed Python distribution of that name" if self.use_distributions else ""
        return PackageNotFoundError(
            f"package {package!r} not found: no ament prefix has {_MARKER_DIR / package} "
            f"(searched: {searched}){extra}; build/install it and source its setup, "
            "or add its prefix to AMENT_PREFIX_PATH")

    def has_package(self, package: str) -> bool:
        """True when ``package`` is known to the index."""
        return self._ament_prefix(package) is not None or self._python_distribution(package) is not None

    def package_prefix(self, package: str) -> Path:
        """``$(find-pkg-prefix PKG)``: the ament prefix, or ``sys.prefix`` for a Python distribution."""
        prefix = self._ament_prefix(package)
        if prefix is not None:
            return prefix
        if self._python_distribution(package) is not None:
            return Path(sys.prefix)
        raise self._not_found(package)

    def share_directory(self, package: str) -> Path:
        """``$(find-pkg-share PKG)``: ``<prefix>/share/PKG``, or the source tree of an editable install."""
        prefix = self._ament_prefix(package)
        if prefix is not None:
            return prefix / "share" / package
        distribution = self._python_distribution(package)
        source = _editable_source(distribution) if distribution is not None else None
        if source is None:
            raise self._not_found(package)
        return source

    def executable(self, package: str, name: str) -> Executable:
        """Resolve ``ros2 run PKG NAME``.

        Raises:
            PackageNotFoundError: unknown package.
            ExecutableNotFoundError: the package has no such executable (lists the ones it has).
        """
        prefix = self._ament_prefix(package)
        if prefix is not None:
            return self._prefix_executable(prefix, package, name)
        distribution = self._python_distribution(package)
        if distribution is None:
            raise self._not_found(package)
        scripts = _console_scripts(distribution)
        if name not in scripts:
            raise ExecutableNotFoundError(
                f"package {package!r} (Python distribution, no ament prefix) has no executable {name!r}; "
                f"its console scripts: {', '.join(sorted(scripts)) or 'none'}")
        return Executable(package, name, _entry_point_command(scripts[name]),
                          f"console script of the {package} distribution")

    @staticmethod
    def _prefix_executable(prefix: Path, package: str, name: str) -> Executable:
        folder = prefix / "lib" / package
        path = folder / name
        if _is_executable_file(path):
            return Executable(package, name, (str(path),), f"ament prefix {prefix}")
        available = sorted(p.name for p in folder.iterdir() if _is_executable_file(p)) if folder.is_dir() else []
        problem = "is not executable" if path.is_file() else "does not exist"
        raise ExecutableNotFoundError(
            f"package {package!r} has no executable {name!r}: {path} {problem} "
            f"(executables in {folder}: {', '.join(available) or 'none'})")
