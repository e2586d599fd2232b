"""Tests of package and executable lookup (fake ament prefixes, the editable venv install)."""

import sys
from pathlib import Path

import pytest
from fake_ament import make_prefix, python_script

from softinduct_ros.launching.errors import ExecutableNotFoundError, PackageNotFoundError
from softinduct_ros.launching.executables import PackageIndex

REPO = Path(__file__).resolve().parents[2]


def test_executable_found_in_prefix_lib_folder(tmp_path: Path) -> None:
    prefix = make_prefix(tmp_path, "fakepkg", {"talker": python_script("print(1)")})
    executable = PackageIndex([prefix], use_distributions=False).executable("fakepkg", "talker")
    assert executable.command == (str(prefix / "lib" / "fakepkg" / "talker"),)


def test_first_prefix_with_the_package_wins(tmp_path: Path) -> None:
    overlay = make_prefix(tmp_path / "overlay", "fakepkg", {"talker": python_script("")})
    underlay = make_prefix(tmp_path / "underlay", "fakepkg", {"talker": python_script("")})
    index = PackageIndex([tmp_path / "empty", overlay, underlay], use_distributions=False)
    assert index.executable("fakepkg", "talker").command[0].startswith(str(overlay))
    assert index.share_directory("fakepkg") == overlay / "share" / "fakepkg"


def test_missing_executable_lists_the_available_ones(tmp_path: Path) -> None:
    prefix = make_prefix(tmp_path, "fakepkg", {"talker": python_script(""), "listener": python_script("")})
    with pytest.raises(ExecutableNotFoundError, match=r"no executable 'relay'.*listener, talker"):
        PackageIndex([prefix], use_distributions=False).executable("fakepkg", "relay")


def test_file_without_execute_permission_is_refused(tmp_path: Path) -> None:
    prefix = make_prefix(tmp_path, "fakepkg", {"talker": python_script("")})
    (prefix / "lib" / "fakepkg" / "talker").chmod(0o644)
    with pytest.raises(ExecutableNotFoundError, match="is not executable"):
        PackageIndex([prefix], use_distributions=False).executable("fakepkg", "talker")


def test_unknown_package_lists_the_searched_prefixes(tmp_path: Path) -> None:
    with pytest.raises(PackageNotFoundError, match=f"'nopkg' not found.*searched: {tmp_path}"):
        PackageIndex([tmp_path], use_distributions=False).executable("nopkg", "x")


def test_editable_install_resolves_console_scripts_and_the_repo_share() -> None:
    index = PackageIndex([])
    executable = index.executable("softinduct_ros", "softinduct")
    assert Path(executable.command[0]).name == "softinduct" or executable.command[0] == sys.executable
    assert index.share_directory("softinduct_ros") == REPO


def test_editable_install_unknown_console_script() -> None:
    with pytest.raises(ExecutableNotFoundError, match="console scripts: .*softinduct"):
        PackageIndex([]).executable("softinduct_ros", "no_such_node")


def test_colcon_install_of_our_package_takes_precedence(tmp_path: Path) -> None:
    prefix = make_prefix(tmp_path, "softinduct_ros", {})
    assert PackageIndex([prefix]).share_directory("softinduct_ros") == prefix / "share" / "softinduct_ros"


def test_from_environment_reads_ament_prefix_path_then_the_venv(tmp_path: Path) -> None:
    index = PackageIndex.from_environment({"AMENT_PREFIX_PATH": f"{tmp_path / 'a'}:{tmp_path / 'b'}"})
    assert index.prefixes == (tmp_path / "a", tmp_path / "b", Path(sys.prefix))
