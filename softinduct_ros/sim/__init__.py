"""Simulated test beds of the seed (pure numpy, no rclpy): revolute joint, continuum manipulator,
bellows joint; their pneumatics, scripted protocols, an in-process runner and bag recording.

- :mod:`pneumatics`: ISO 6358 valves, polytropic chambers, regulator and transducer limits.
- :mod:`muscle`: Smart Braid McKibben muscles (force fitted to Table 5.2, braid inductance).
- :mod:`revolute`, :mod:`continuum`, :mod:`bellows_joint`: the beds (``step(command, dt)``).
- :mod:`protocols`: calibration / verification valve sequences; :mod:`runner`: :func:`run`.
- :mod:`recording`: rosbag2 MCAP of the graph's topics (emulated LDC1614 on ``/inductance``).
"""

from softinduct_ros.sim.bellows_joint import BellowsConfig, BellowsJoint
from softinduct_ros.sim.continuum import ContinuumConfig, ContinuumManipulator
from softinduct_ros.sim.errors import SimConfigError, SimError
from softinduct_ros.sim.plant import Observation, PlantModel, SimStatus
from softinduct_ros.sim.pneumatics import PneumaticConfig
from softinduct_ros.sim.protocols import BedKind, ProtocolKind, Schedule, schedule_for
from softinduct_ros.sim.recording import BagRecorder, RecordingConfig
from softinduct_ros.sim.revolute import RevoluteConfig, RevoluteJoint
from softinduct_ros.sim.runner import Controller, RunOptions, RunResult, build_bed, recording_config_for, run

__all__ = [
    "BagRecorder",
    "BedKind",
    "BellowsConfig",
    "BellowsJoint",
    "ContinuumConfig",
    "ContinuumManipulator",
    "Controller",
    "Observation",
    "PlantModel",
    "PneumaticConfig",
    "ProtocolKind",
    "RecordingConfig",
    "RevoluteConfig",
    "RevoluteJoint",
    "RunOptions",
    "RunResult",
    "Schedule",
    "SimConfigError",
    "SimError",
    "SimStatus",
    "build_bed",
    "recording_config_for",
    "run",
    "schedule_for",
]
