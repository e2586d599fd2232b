"""The launcher behind ``softinduct launch`` / ``softinduct run`` (pure: no rclpy).

- :mod:`.launch_file`: parse and check ROS 2 YAML launch files into a :class:`LaunchDescription`.
- :mod:`.substitution`: the ``$(...)`` substitutions they use.
- :mod:`.executables`: find packages and executables like ``ros2 run`` (plus editable installs).
- :mod:`.supervisor`: run the processes, prefix their output, stop them with escalation.
"""

from softinduct_ros.launching.executables import Executable, PackageIndex
from softinduct_ros.launching.launch_file import (
    LaunchArgument,
    LaunchDescription,
    NodeLaunch,
    OnExit,
    declared_arguments,
    load_launch_file,
)
from softinduct_ros.launching.supervisor import (
    ExitKind,
    LaunchResult,
    ProcessOutcome,
    ProcessSpec,
    ShutdownTimeouts,
    Supervisor,
)

__all__ = [
    "Executable",
    "ExitKind",
    "LaunchArgument",
    "LaunchDescription",
    "LaunchResult",
    "NodeLaunch",
    "OnExit",
    "PackageIndex",
    "ProcessOutcome",
    "ProcessSpec",
    "ShutdownTimeouts",
    "Supervisor",
    "declared_arguments",
    "load_launch_file",
]
