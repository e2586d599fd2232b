# Continuum manipulator in simulation (launch/continuum_sim.launch.yaml): the settings that differ
# from each node's own config file (config/<node>.yaml, which lists every parameter with its
# unit). The calibration (Eq 4.2 lengths, Eq 5.11, Eq 5.13) comes from the launch argument
# `calibration` (default config/experiments/continuum.yaml) and is loaded before this file, so
# nothing here touches calibrated values.
plant_sim:
  ros__parameters:
    model: continuum                # Ch V §5.3: two McKibben muscles on a flexible spine
    publish_rate_hz: 250.0          # coil inductances, pressures, ground truth [Hz] (= sensing rate)
ldc1614_reader:
  ros__parameters:
    backend: sim                    # emulated chip fed by plant_sim's /sim/coil_inductance
    channel_names: [muscle_1, muscle_2]      # = plant_sim's actuator names
    sample_rate_hz: 250.0           # §5.3.4: 250 Hz loop [Hz]
    tank_capacitance_f: [3.9e-10, 3.9e-10]   # Smart Braid tanks, 390 pF (Ch IV) [F]
    inductance_min_h: [2.0e-6, 2.0e-6]       # simulated braids: 2.5-3.6 uH over the calibration sweep [H]
    inductance_max_h: [8.0e-6, 8.0e-6]       # [H]
joint_estimator:
  ros__parameters:
    mode: continuum_inductance      # Eq 5.11: tip angle from both inductances (the seed's feedback)
    joint_names: [alpha]            # the plant's truth name, so `softinduct report` pairs them
    input_names: [muscle_1, muscle_2]
    sample_rate_hz: 250.0           # [Hz]
controller:
  ros__parameters:
    mode: continuum_rate            # Eqs 5.12-5.16: integrate dP/dt = k_c e / a_cp
    feedback: estimate              # estimate (Smart Braids) | ground_truth (/sim/ground_truth alpha)
    joint_names: [alpha]
    actuator_names: [muscle_1, muscle_2]
    rate_hz: 250.0                  # §5.3.4: 250 Hz [Hz]
pneumatics:
  ros__parameters:
    backend: sim                    # /valve_command to plant_sim only
    actuator_names: [muscle_1, muscle_2]
    publish_on_setpoint: true       # no sampling delay between controller and valves (docs/performance.md)
    max_pressure_pa: [200000.0, 200000.0]   # §5.3.4: at most 0.20 MPa per muscle [Pa]
reference:
  ros__parameters:
    sequence: revolute_protocol     # the seed's 21 pseudo-random steps in +-30 deg (also used in §5.3.4)
    joint_names: [alpha]
    wait_for_subscribers: 1         # start once the controller listens
    start_delay_s: 3.0              # then let the loop settle at 0 rad before the first step [s]
