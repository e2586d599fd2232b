"""The emulated LDC1614 of a simulated bed, read through the real driver on the simulated clock.

The same arrangement as :class:`~softinduct_ros.sim.recording.BagRecorder` (chip configured by
:func:`~softinduct_ros.ldc1614.derive_config` for the bed's inductance range and tank, seed noise
0.24 nH RMS), but owned by the closed loop so that the scan the estimator uses is the scan that
is recorded on ``/inductance``. Channel ``i`` is actuator ``i`` of the bed, named as the
estimators expect (Smart Braids ``muscle_1, muscle_2``; bellows circuits ``L_1a, L_2a, L_3b,
L_4b``, §6.4.1).
"""

from __future__ import annotations

import math

import numpy as np

from softinduct_ros.ldc1614 import EmulatedBus, Ldc1614, Ldc1614Emulator, SensorSpec, SimulatedClock, derive_config
from softinduct_ros.ldc1614.driver import Scan
from softinduct_ros.sim.plant import Observation, PlantModel
from softinduct_ros.sim.protocols import BedKind
from softinduct_ros.sim.recording import RecordingConfig
from softinduct_ros.sim.runner import recording_config_for

__all__ = ["CHANNEL_NAMES", "EmulatedLdc"]

#: Inductance channel names per bed (the calibration / joint_estimator nodes' defaults).
CHANNEL_NAMES: dict[BedKind, tuple[str, ...]] = {
    BedKind.REVOLUTE: ("muscle_1", "muscle_2"),
    BedKind.CONTINUUM: ("muscle_1", "muscle_2"),
    BedKind.BELLOWS: ("L_1a", "L_2a", "L_3b", "L_4b"),
}


class EmulatedLdc:
    """An LDC1614 emulator fed with a bed's true coil inductances.

    Args:
        kind: which bed (channel names, seed tank and sensing rate).
        bed: the bed (its inductance range configures the chip).
        seed: seed of the chip's noise.
        config: tank and rates (default: the seed's, :func:`recording_config_for`).
    """

    def __init__(self, kind: BedKind, bed: PlantModel, seed: int | None = 0,
                 config: RecordingConfig | None = None) -> None:
        self.config = config or recording_config_for(kind)
        self.channel_names = CHANNEL_NAMES[kind]
        self._latest_h = np.full(len(bed.actuator_names), math.nan)
        self._clock = SimulatedClock(bed.time_s)
        cfg = self.config
        spec = SensorSpec(tank_capacitance_f=cfg.tank_capacitance_f, inductance_range_h=bed.inductance_range_h,
                          quality_factor=cfg.quality_factor)
        emulator = Ldc1614Emulator(clock=self._clock, tank_capacitance_f=cfg.tank_capacitance_f,
                                   series_resistance_ohm=cfg.series_resistance_ohm, rng=seed)
        emulator.set_inductance_source(lambda channel, _t: float(self._latest_h[channel]))
        self._chip = Ldc1614(EmulatedBus([emulator]), derive_config([spec] * len(self._latest_h),
                                                                      sample_rate_hz=cfg.sensing_rate_hz),
                             clock=self._clock)
        self._chip.configure()

    @property
    def period_s(self) -> float:
        """Scan period (s): 1 / sensing rate."""
        return 1.0 / self.config.sensing_rate_hz

    def scan(self, observation: Observation) -> Scan:
        """Read one scan of the coils of ``observation`` at its time (stamp = ``observation.time_s``)."""
        self._latest_h[:] = observation.coil_inductance_h
        self._clock.now_s = observation.time_s
        return self._chip.read_scan()
