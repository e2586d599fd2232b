"""A fake ament prefix in a temporary folder: package markers, lib/<pkg>/<exe> scripts, share/<pkg>."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["make_prefix", "python_script"]


def python_script(body: str) -> str:
    """An executable Python script (this interpreter, no site: starts in milliseconds)."""
    return f"#!{sys.executable} -S\n{body}\n"


def make_prefix(root: Path, package: str, executables: dict[str, str]) -> Path:
    """Create an ament prefix at ``root`` holding ``package`` with these executable scripts."""
    marker = root / "share" / "ament_index" / "resource_index" / "packages" / package
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.write_text("")
    (root / "share" / package / "launch").mkdir(parents=True, exist_ok=True)
    lib = root / "lib" / package
    lib.mkdir(parents=True, exist_ok=True)
    for name, text in executables.items():
        path = lib / name
        path.write_text(text)
        path.chmod(0o755)
    return root
