"""``make setup`` stops with one clear sentence when a prerequisite is missing or an install fails."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from ros_testing import REPO

BOOTSTRAP = REPO / "tools" / "bootstrap.sh"
TOOLS = ("bash", "cat", "sha256sum", "cut", "uname", "dirname", "git", "rm", "mkdir", "touch", "cc", "c++", "cmake")


def _bin_dir(tmp_path: Path, without: str = "") -> Path:
    """A PATH folder with the tools the bootstrap needs (minus ``without``) and the real python3."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in TOOLS:
        found = shutil.which(tool)
        if tool != without and found:
            (bin_dir / tool).symlink_to(found)
    (bin_dir / "python3").symlink_to(os.path.realpath(sys.executable))
    return bin_dir


def _clone(tmp_path: Path) -> Path:
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True, timeout=60)
    # Bring uncommitted bootstrap changes along so the test checks the working tree.
    shutil.copy(BOOTSTRAP, clone / "tools" / "bootstrap.sh")
    return clone


def _run(clone: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["bash", str(clone / "tools" / "bootstrap.sh")], check=False, capture_output=True, text=True,
                          env=env, timeout=300)


def test_missing_cmake_is_named_and_nothing_is_created(tmp_path: Path) -> None:
    clone = _clone(tmp_path)
    env = {"PATH": str(_bin_dir(tmp_path, without="cmake")), "HOME": str(tmp_path)}
    result = _run(clone, env)
    assert result.returncode != 0
    assert "cmake is missing" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not (clone / ".venv").exists()


def test_unsupported_python_is_named(tmp_path: Path) -> None:
    clone = _clone(tmp_path)
    fake = tmp_path / "python3.9"
    fake.write_text("#!/bin/sh\necho 3.9\n")
    fake.chmod(0o755)
    env = {"PATH": str(_bin_dir(tmp_path)), "HOME": str(tmp_path), "PYTHON": str(fake)}
    result = _run(clone, env)
    assert result.returncode != 0
    assert "Python 3.9 is not supported" in result.stderr
    assert not (clone / ".venv").exists()


def test_a_failed_install_is_not_trusted_by_the_next_run(tmp_path: Path) -> None:
    clone = _clone(tmp_path)
    empty_index = tmp_path / "no-packages"
    empty_index.mkdir()
    env = {"PATH": str(_bin_dir(tmp_path)), "HOME": str(tmp_path), "PIP_NO_INDEX": "1",
           "PIP_FIND_LINKS": str(empty_index), "PIP_CONFIG_FILE": os.devnull}
    first = _run(clone, env)
    assert first.returncode != 0
    assert "make setup:" in first.stderr and "failed" in first.stderr
    assert not (clone / ".venv" / ".softinduct" / "requirements").exists()
    second = _run(clone, env)
    assert second.returncode != 0
    assert "rebuilding .venv" in second.stdout
