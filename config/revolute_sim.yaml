# Revolute joint in simulation (launch/revolute_sim.launch.yaml): the settings that differ from
# each node's own config file (config/<node>.yaml, which lists every parameter with its unit).
# `softinduct experiment revolute` writes a copy of this file with the calibration it fitted
# from a simulated sweep merged in (calibration, joint_estimator and controller sections).
plant_sim:
  ros__parameters:
    model: revolute
    publish_rate_hz: 500.0          # coil inductances, pressures, ground truth [Hz]
ldc1614_reader:
  ros__parameters:
    backend: sim                    # fed by plant_sim's /sim/coil_inductance
    sample_rate_hz: 1000.0          # the seed sensed at 1 kHz [Hz]
    # simulated braids (seed's c = 0 convention, sim/muscle.py): 3.05-6.88 uH over the 290-232.5 mm
    # stroke, 2.6-7.7 uH over the calibration sweep (config/experiments/revolute.yaml) [H]
    inductance_min_h: [2.0e-6, 2.0e-6]
    inductance_max_h: [8.0e-6, 8.0e-6]
joint_estimator:
  ros__parameters:
    mode: revolute
    joint_names: [alpha]
    sample_rate_hz: 1000.0
    # Redundancy check on, judged only while both muscles are above 0.08 MPa (slack cables below
    # make the two angles disagree without a faulty sensor; softinduct_ros/estimation/faults.py).
    fault_detection: true
    fault_min_pressure_pa: 80000.0
controller:
  ros__parameters:
    mode: revolute_pid              # the seed's scheme (Eqs 5.6-5.8); revolute_joint: joint-level
    feedback: estimate              # estimate (Smart Braids) | ground_truth (encoder)
    joint_names: [alpha]            # reference and estimate
    ground_truth_names: [alpha_encoder]   # feedback: ground_truth reads the encoder (Eq 5.9), not the exact angle
    # 0: one cycle per estimate (~500-1000/s) instead of the seed's 250 Hz timer. In the composed
    # process (EventsExecutor, reader at 1 kHz) the 250 Hz timer was starved on this 2-core machine:
    # 0-33 set-points/s reached the valves, the pneumatics watchdog vented, and the loop broke down
    # (32 deg steady RMS over 3 steps); per estimate: 0.92 deg. In-process the rate makes no
    # difference (0.51 deg at 250 Hz and at 1 kHz, same 3 steps).
    rate_hz: 0.0
pneumatics:
  ros__parameters:
    backend: sim
    publish_on_setpoint: true       # no sampling delay between controller and valves (docs/performance.md)
    max_pressure_pa: [310000.0, 310000.0]   # seed §5.2.3: system pressure limited to 0.31 MPa [Pa]
reference:
  ros__parameters:
    sequence: revolute_protocol     # 21 pseudo-random steps in +-30 deg, 10 s each
    joint_names: [alpha]
    wait_for_subscribers: 1         # start once the controller listens (the recorder subscribes within its 0.5 s discovery)
    start_delay_s: 3.0              # then let the loop settle before the first step [s]
