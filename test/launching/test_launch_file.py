"""Tests of the YAML launch-file parser: the supported subset and its FILE:LINE errors."""

import textwrap
from pathlib import Path

import pytest
import yaml
from fake_ament import make_prefix, python_script

from softinduct_ros.launching.errors import LaunchError, LaunchFileError
from softinduct_ros.launching.executables import PackageIndex
from softinduct_ros.launching.launch_file import (
    LaunchDescription,
    OnExit,
    declared_arguments,
    load_launch_file,
)


@pytest.fixture
def index(tmp_path: Path) -> PackageIndex:
    prefix = make_prefix(tmp_path / "prefix", "demo", {"talker": python_script(""), "listener": python_script("")})
    return PackageIndex([prefix], use_distributions=False)


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(textwrap.dedent(text).lstrip("\n"))
    return path


def _load(path: Path, index: PackageIndex, **arguments: str) -> LaunchDescription:
    return load_launch_file(path, arguments, index, environ={"ROBOT": "arm1"})


def _ros_args(command: tuple[str, ...]) -> list[str]:
    return list(command[command.index("--ros-args") + 1:])


def test_node_command_line_has_name_namespace_params_and_remaps(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", """
        launch:
        - node:
            pkg: demo
            exec: talker
            name: talker1
            namespace: robot
            args: "--verbose 3"
            param:
            - {name: rate_hz, value: 250.0}
            - {name: label, value: "hello world"}
            remap:
            - {from: /chatter, to: /talk}
        """)
    node = _load(path, index).nodes[0]
    command = node.command_line()
    assert command[0] == str(tmp_path / "prefix" / "lib" / "demo" / "talker")
    assert command[1:3] == ("--verbose", "3")
    assert _ros_args(command) == ["-r", "__node:=talker1", "-r", "__ns:=/robot", "-p", "rate_hz:=250.0",
                                  "-p", "label:='hello world'", "-r", "/chatter:=/talk"]
    assert node.fully_qualified_name == "/robot/talker1"


def test_argument_default_and_override_reach_the_parameter(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", """
        launch:
        - arg: {name: rate, default: "100"}
        - node: {pkg: demo, exec: talker, param: [{name: rate_hz, value: "$(var rate)"}]}
        """)
    assert _load(path, index).nodes[0].parameters == (("rate_hz", 100),)
    assert _load(path, index, rate="1000.5").nodes[0].parameters == (("rate_hz", 1000.5),)


def test_env_substitution_and_let(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", """
        launch:
        - let: {name: ns, value: "$(env ROBOT)_$(env MISSING sim)"}
        - node: {pkg: demo, exec: talker, namespace: "$(var ns)"}
        """)
    assert _load(path, index).nodes[0].namespace == "/arm1_sim"


def test_include_passes_arguments_and_inherits_nothing_back(tmp_path: Path, index: PackageIndex) -> None:
    _write(tmp_path, "child.launch.yaml", """
        launch:
        - arg: {name: who, default: nobody}
        - let: {name: private, value: "x"}
        - node: {pkg: demo, exec: listener, name: "$(var who)"}
        """)
    path = _write(tmp_path, "parent.launch.yaml", """
        launch:
        - include:
            file: "$(dirname)/child.launch.yaml"
            arg: [{name: who, value: listener7}]
        - node: {pkg: demo, exec: talker, name: "t_$(var who)"}
        """)
    with pytest.raises(LaunchFileError, match=r"parent.launch.yaml:5: .*'who' is not defined"):
        _load(path, index)
    first = _write(tmp_path, "only_include.launch.yaml", """
        launch:
        - include: {file: "$(dirname)/child.launch.yaml", arg: [{name: who, value: listener7}]}
        """)
    assert [n.name for n in _load(first, index).nodes] == ["listener7"]


def test_command_line_arguments_may_target_an_included_file(tmp_path: Path, index: PackageIndex) -> None:
    _write(tmp_path, "child.launch.yaml", """
        launch:
        - arg: {name: who}
        - node: {pkg: demo, exec: listener, name: "$(var who)"}
        """)
    path = _write(tmp_path, "parent.launch.yaml", """
        launch:
        - include: {file: "$(dirname)/child.launch.yaml"}
        """)
    assert _load(path, index, who="from_cli").nodes[0].name == "from_cli"


def test_parameter_files_come_before_inline_and_lists_go_to_a_generated_file(
        tmp_path: Path, index: PackageIndex) -> None:
    params = _write(tmp_path, "p.yaml", "/**:\n  ros__parameters:\n    gain: 1.0\n")
    path = _write(tmp_path, "a.launch.yaml", f"""
        launch:
        - node:
            pkg: demo
            exec: talker
            name: t
            param:
            - {{name: pid, param: [{{name: kp, value: 2.0}}, {{name: limits, value: [1, 2.5]}}]}}
            - {{from: "{params}"}}
        """)
    node = _load(path, index).nodes[0]
    assert node.generated_parameters == {"/**": {"ros__parameters": {"pid": {"limits": [1.0, 2.5]}}}}
    generated = node.write_generated_parameters(tmp_path)
    assert generated is not None
    assert yaml.safe_load(generated.read_text()) == node.generated_parameters
    assert _ros_args(node.command_line(generated)) == [
        "-r", "__node:=t", "--params-file", str(params), "--params-file", str(generated), "-p", "pid.kp:=2.0"]


def test_command_line_needs_the_generated_file_when_there_are_lists(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", """
        launch:
        - node: {pkg: demo, exec: talker, param: [{name: names, value: [a, b]}]}
        """)
    with pytest.raises(LaunchError, match="write_generated_parameters"):
        _load(path, index).nodes[0].command_line()


def test_group_pushes_namespace_and_scopes_variables(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", """
        launch:
        - let: {name: tag, value: outer}
        - group:
            children:
            - push-ros-namespace: {namespace: left}
            - let: {name: tag, value: inner}
            - node: {pkg: demo, exec: talker, name: "a_$(var tag)", namespace: arm}
            - node: {pkg: demo, exec: talker, name: b, namespace: /absolute}
        - node: {pkg: demo, exec: listener, name: "c_$(var tag)"}
        """)
    nodes = _load(path, index).nodes
    assert [(n.name, n.namespace) for n in nodes] == [
        ("a_inner", "/left/arm"), ("b", "/absolute"), ("c_outer", None)]


def test_conditions_skip_entries(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", """
        launch:
        - arg: {name: sim, default: "true"}
        - node: {pkg: demo, exec: talker, name: simulated, if: "$(var sim)"}
        - node: {pkg: demo, exec: talker, name: hardware, unless: "$(var sim)"}
        """)
    assert [n.name for n in _load(path, index).nodes] == ["simulated"]
    assert [n.name for n in _load(path, index, sim="false").nodes] == ["hardware"]


def test_on_exit_shutdown_respawn_and_unique_labels(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", """
        launch:
        - node: {pkg: demo, exec: talker, on_exit: shutdown}
        - node: {pkg: demo, exec: talker, respawn: "true", respawn_delay: 0.5}
        """)
    description = _load(path, index)
    assert [(n.label, n.on_exit, n.respawn, n.respawn_delay_s) for n in description.nodes] == [
        ("talker", OnExit.SHUTDOWN, False, 0.0), ("talker-2", OnExit.CONTINUE, True, 0.5)]
    chosen = description.with_shutdown_on_exit(("talker-2",))
    assert chosen.nodes[1].on_exit is OnExit.SHUTDOWN


def test_with_shutdown_on_exit_of_an_unknown_node(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", "launch:\n- node: {pkg: demo, exec: talker}\n")
    with pytest.raises(LaunchError, match=r"no node 'reference'.*nodes: talker"):
        _load(path, index).with_shutdown_on_exit(("reference",))


# --- errors, each with FILE:LINE -------------------------------------------------------------

_ERRORS = {
    "unknown key": ("launch:\n- node:\n    pkg: demo\n    exec: talker\n    respwan: true\n",
                    5, "unknown key 'respwan'"),
    "unknown entry": ("launch:\n- arg: {name: a, default: b}\n- executable: {cmd: ls}\n",
                      3, "unknown entry 'executable'"),
    "unknown executable": ("launch:\n- node:\n    pkg: demo\n    exec: talkr\n",
                           4, "no executable 'talkr'.*listener, talker"),
    "unknown package": ("launch:\n- node: {pkg: nopkg, exec: talker}\n", 2, "package 'nopkg' not found"),
    "undefined variable": ("launch:\n- node:\n    pkg: demo\n    exec: talker\n    name: $(var who)\n",
                           5, "'who' is not defined"),
    "missing include": ("launch:\n- include:\n    file: /no/such.launch.yaml\n", 3, "does not exist"),
    "missing parameter file": (("launch:\n- node:\n    pkg: demo\n    exec: talker\n    param:\n"
                               "    - from: /no/params.yaml\n"), 6, "parameter file /no/params.yaml does not exist"),
    "required argument": ("launch:\n- arg: {name: port}\n", 2, "'port' is required .*port:=VALUE"),
    "bad on_exit": ("launch:\n- node: {pkg: demo, exec: talker,\n    on_exit: restart}\n",
                    3, "on_exit supports only 'shutdown'"),
    "malformed yaml": ("launch:\n- node: {pkg: demo\n- node: x\n", 3, "malformed YAML"),
    "mixed list": (("launch:\n- node:\n    pkg: demo\n    exec: talker\n    param:\n"
                   "    - {name: x, value: [1, a]}\n"), 6, "a list must hold one type"),
    "bad node name": ("launch:\n- node: {pkg: demo, exec: talker, name: 2fast}\n", 2, "invalid node name"),
    "duplicate key": ("launch:\n- node:\n    pkg: demo\n    pkg: other\n    exec: talker\n", 4, "duplicate key"),
}


@pytest.mark.parametrize("case", sorted(_ERRORS))
def test_errors_name_file_and_line(tmp_path: Path, index: PackageIndex, case: str) -> None:
    text, line, message = _ERRORS[case]
    path = tmp_path / "bad.launch.yaml"
    path.write_text(text)
    with pytest.raises(LaunchFileError, match=f"{path}:{line}: .*{message}"):
        _load(path, index)


def test_unknown_command_line_argument(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", "launch:\n- arg: {name: rate, default: '1'}\n")
    with pytest.raises(LaunchFileError, match=r"unknown launch argument\(s\) rte \(declared: rate\)"):
        _load(path, index, rte="2")


def test_include_argument_the_child_does_not_declare(tmp_path: Path, index: PackageIndex) -> None:
    _write(tmp_path, "child.launch.yaml", "launch:\n- arg: {name: who, default: x}\n")
    path = _write(tmp_path, "parent.launch.yaml", """
        launch:
        - include:
            file: "$(dirname)/child.launch.yaml"
            arg:
            - {name: whom, value: y}
        """)
    with pytest.raises(LaunchFileError, match=r"parent.launch.yaml:5: include passes argument 'whom'.*declares: who"):
        _load(path, index)


def test_include_cycle_is_reported(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "loop.launch.yaml", "launch:\n- include: {file: \"$(filename)\"}\n")
    with pytest.raises(LaunchFileError, match="include cycle"):
        _load(path, index)


def test_declared_arguments_without_evaluating(tmp_path: Path) -> None:
    path = _write(tmp_path, "a.launch.yaml", """
        launch:
        - arg: {name: port, description: "I2C bus device"}
        - group:
            children:
            - arg: {name: rate, default: "$(env RATE 1000)", choices: [{value: "1000"}, {value: "250"}]}
        """)
    arguments = declared_arguments(path)
    assert [(a.name, a.default, a.choices, a.location.line) for a in arguments] == [
        ("port", None, (), 2), ("rate", "$(env RATE 1000)", ("1000", "250"), 5)]


def test_choices_are_enforced(tmp_path: Path, index: PackageIndex) -> None:
    path = _write(tmp_path, "a.launch.yaml", "launch:\n- arg: {name: mode, default: sim, choices: [{value: sim}, {value: hw}]}\n")
    with pytest.raises(LaunchFileError, match="'mode' = 'fake' is not one of sim, hw"):
        _load(path, index, mode="fake")
