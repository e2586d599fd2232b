"""colcon builds both packages on the venv underlay into the layout ``ros2 run`` resolves."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from ros_testing import REPO, console_scripts

pytestmark = pytest.mark.slow


def test_colcon_build_installs_every_executable_and_the_ament_index(tmp_path: Path) -> None:
    result = subprocess.run(["bash", str(REPO / "tools" / "colcon_build.sh"), str(tmp_path)],
                            check=False, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    install = tmp_path / "install"
    for package in ("softinduct_msgs", "softinduct_ros"):
        assert (install / package / "share" / "ament_index" / "resource_index" / "packages" / package).is_file()
        assert (install / package / "share" / package / "package.xml").is_file()
    scripts = console_scripts()
    assert "softinduct" in scripts
    for name in scripts:
        executable = install / "softinduct_ros" / "lib" / "softinduct_ros" / name
        assert executable.is_file() and os.access(executable, os.X_OK), name
    installed_config = install / "softinduct_ros" / "share" / "softinduct_ros" / "config"
    for config in (*(REPO / "config").glob("*.yaml"), *(REPO / "config").glob("*.xml")):
        assert (installed_config / config.name).is_file(), config.name
    generated = install / "softinduct_msgs" / "lib"
    assert any(generated.rglob("_inductance_array.py")), "generated Python message module missing"
