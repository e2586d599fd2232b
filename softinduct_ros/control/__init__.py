"""Pure control core (no rclpy): PID, pressure safety, reference sequences and the seed's controllers.

- :mod:`pid`: PID with output/integral limits, anti-windup, derivative filter (ros2_control-like).
- :mod:`safety`: pressure limits, slew limit, watchdog, e-stop latch (the pneumatics node's core).
- :mod:`reference`: the protocol's frozen step sequences and YAML-defined sequences.
- :mod:`revolute`: antagonistic revolute joint (Ch V §5.2): per-actuator PIDs and a joint-level
  controller with an explicit preload loop.
- :mod:`continuum`: continuum manipulator (Ch V §5.3): rate feedback and feed-forward.
- :mod:`bellows`: bellows joint orientation (Ch VI §6.4.3).
- :mod:`rate`: shared integrating differential-pressure core of continuum and bellows.
- :mod:`derivatives`: windowed rate estimates (moving average, regression), also for estimation.
- :mod:`loop`: shared loop conventions (dt rules, status, invalid-input fallback).
- :mod:`checks`, :mod:`errors`: config validation helpers and exceptions.
"""

__all__: list[str] = []
