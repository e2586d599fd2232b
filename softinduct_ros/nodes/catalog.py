"""The node executables, their topics and parameters: the source of ``docs/nodes.md``.

Parameters come from each node module's ``PARAMETERS`` (the specs the node declares), so the
document cannot drift from the code; ``test/nodes/test_catalog.py`` fails when ``docs/nodes.md``
is not what :func:`nodes_markdown` generates (``python -m softinduct_ros.nodes.catalog`` rewrites it).
"""

from __future__ import annotations

import importlib
import sys
from dataclasses import dataclass
from pathlib import Path

from softinduct_ros.nodes.parameters import ParameterSpec

__all__ = ["NODES", "NodeEntry", "nodes_markdown"]


@dataclass(frozen=True)
class NodeEntry:
    """One executable: its module, what it does, and its default topics."""

    executable: str
    summary: str
    publishes: tuple[str, ...]
    subscribes: tuple[str, ...] = ()
    services: tuple[str, ...] = ()

    @property
    def parameters(self) -> tuple[ParameterSpec, ...]:
        """The parameters the node declares."""
        return tuple(importlib.import_module(f"softinduct_ros.nodes.{self.executable}").PARAMETERS)


NODES: tuple[NodeEntry, ...] = (
    NodeEntry("ldc1614_reader", "LDC1614 scans (real I2C or the register-level emulator) at sample_rate_hz",
              ("/inductance (softinduct_msgs/InductanceArray, sensor QoS)",),
              ("/sim/coil_inductance (sim backend: true coil inductances from plant_sim)",)),
    NodeEntry("calibration", "inductance -> actuator lengths (Eqs 4.2, 5.2) with validity",
              ("/actuator_lengths (softinduct_msgs/ActuatorLengthArray, sensor QoS)",),
              ("/inductance",)),
    NodeEntry("joint_estimator", "joint state from lengths or inductances: revolute (Eqs 5.1-5.5, compliance "
              "compensation), continuum (Eqs 5.10-5.11), bellows (Eq 6.2, Table 6.3)",
              ("/joint_states (sensor_msgs/JointState)", "/joint_estimate (softinduct_msgs/JointEstimate)"),
              ("/actuator_lengths", "/pressures", "/inductance (bellows, continuum_inductance)")),
    NodeEntry("controller", "pressure set-points: revolute_pid (Eqs 5.6-5.8), revolute_joint, continuum_rate "
              "(Eqs 5.12-5.16), continuum_feedforward (Eq 5.13), bellows_rate (Eqs 6.14-6.16)",
              ("/pressure_setpoint (softinduct_msgs/PressureArray)",),
              ("/joint_reference", "/joint_estimate or /joint_states or /sim/ground_truth", "/actuator_lengths",
               "/pressures")),
    NodeEntry("pneumatics", "the last line of defence: limits, slew, watchdog, latched e-stop; valve output "
              "(topic or MCP4728 DAC) and optional ADS1115 pressure input",
              ("/valve_command (softinduct_msgs/PressureArray, fixed rate)", "/pressures (ads1115 backend)"),
              ("/pressure_setpoint", "/estop (std_msgs/Bool, transient local)"),
              ("~/activate", "~/deactivate", "~/reset_estop (std_srvs/Trigger)")),
    NodeEntry("plant_sim", "simulated test bed of the seed (revolute, continuum, bellows) in real time",
              ("/sim/coil_inductance", "/pressures", "/sim/ground_truth (sensor_msgs/JointState)",
               "/sim/actuator_lengths", "/clock (optional)"),
              ("/valve_command",)),
    NodeEntry("reference", "the seed's step sequences (or a YAML file); ends the process when done",
              ("/joint_reference (sensor_msgs/JointState)",)),
    NodeEntry("recorder", "raw (CDR) recording of topics into a rosbag2 MCAP bag, crash-safe flushing",
              ("bag folder: metadata.yaml + .mcap",), ("all / listed / regex topics",),
              ("~/pause", "~/resume", "~/split (std_srvs/Trigger)")),
    NodeEntry("player", "replays a bag's raw messages with their timing (rate, loop, offset, remap, /clock)",
              ("the bag's topics", "/clock (optional)"), (), ("~/pause", "~/resume", "~/play_next")),
)


def _value(spec: ParameterSpec) -> str:
    text = repr(spec.default) if spec.kind is str and not spec.array else str(spec.default)
    return f"`{text}`"


def _limits(spec: ParameterSpec) -> str:
    parts = []
    if spec.min_value is not None or spec.max_value is not None:
        parts.append(f"[{'' if spec.min_value is None else spec.min_value}, "
                     f"{'' if spec.max_value is None else spec.max_value}]")
    if spec.choices:
        parts.append(" / ".join(spec.choices))
    if spec.read_only:
        parts.append("read-only")
    return "; ".join(parts)


def _node_section(entry: NodeEntry) -> list[str]:
    lines = [f"## `{entry.executable}`", "", entry.summary + ".", ""]
    for title, items in (("Publishes", entry.publishes), ("Subscribes", entry.subscribes),
                         ("Services", entry.services)):
        if items:
            lines.append(f"- {title}: " + "; ".join(items))
    lines += ["", "| parameter | default | unit | limits | description |", "| --- | --- | --- | --- | --- |"]
    for spec in entry.parameters:
        description = spec.description.replace("|", "\\|")
        lines.append(f"| `{spec.name}` | {_value(spec)} | {spec.unit} | {_limits(spec)} | {description} |")
    return [*lines, ""]


def nodes_markdown() -> str:
    """The whole ``docs/nodes.md``."""
    lines = ["# Nodes", "", "Generated from the parameter declarations by `python -m softinduct_ros.nodes.catalog`;",
             "a test fails when this file is out of date. Every node also publishes `/diagnostics`.", ""]
    for entry in NODES:
        lines += _node_section(entry)
    return "\n".join(lines)


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "docs" / "nodes.md"
    target.write_text(nodes_markdown(), encoding="utf-8")
    print(f"wrote {target}")
