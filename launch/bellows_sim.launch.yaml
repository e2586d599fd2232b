# Bellows joint of the seed (Ch VI) in simulation: four bellows around a central cable, four
# inductance circuits (two per half, Table 6.3), orientation (u, v) control (Eqs 6.14-6.16);
# plant, sensing, estimation, control, safety and recording, each node in its own process.
#
#   softinduct launch launch/bellows_sim.launch.yaml [end_mass_kg:=9.0 kd:=0.1 sequence:=bellows_9kg] ...
#   ros2 launch softinduct_ros bellows_sim.launch.yaml          (on a full ROS 2 install)
#
# Every node reads its own config file (config/<node>.yaml), then `calibration` (default
# config/experiments/bellows.yaml: the Table 6.3 two-sensor 4th-order fits to the simulated
# circuits, from `softinduct simulate bellows --calibrate-to`), then `params` (default
# config/bellows_sim.yaml). No calibration node: the bellows circuits map to orientation
# directly (Table 6.3), there are no actuator lengths to calibrate. The launch ends when the
# reference node has played its sequence. Metrics: softinduct report BAG --truth u_imu,v_imu.
launch:
  - arg: {name: params, default: "$(find-pkg-share softinduct_ros)/config/bellows_sim.yaml",
          description: "per-node overrides for this run (sections plant_sim, ldc1614_reader, ...)"}
  - arg: {name: calibration, default: "$(find-pkg-share softinduct_ros)/config/experiments/bellows.yaml",
          description: "fitted orientation calibration (joint_estimator models.*, controller, pneumatics)"}
  - arg: {name: sequence, default: bellows_0kg, description: "reference protocol (§6.4.3)",
          choices: [{value: bellows_0kg}, {value: bellows_9kg}]}
  - arg: {name: steps, default: "3", description: "reference steps to play (0: all ten of the protocol)"}
  - arg: {name: step_duration_s, default: "10.0", description: "seconds per reference step (seed: 10)"}
  - arg: {name: end_mass_kg, default: "0.0", description: "mass at the end of the 38 cm arm [kg] (seed: 0, 9)"}
  - arg: {name: kd, default: "0.0", description: "controller k_d of Eq 6.16 (seed: 0 for 0 kg, 0.1 for 9 kg)"}
  - arg: {name: seed, default: "0", description: "plant noise seed"}
  - arg: {name: bag_dir, default: bags, description: "where the recorder writes"}
  - arg: {name: bag_name, default: "", description: "bag folder name (empty: timestamped)"}
  - arg: {name: realtime_priority, default: "0",
          description: "SCHED_FIFO priority 1-99 of the sensing-to-valve nodes (0: normal scheduling; needs permission)"}
  - arg: {name: recorder_priority, default: "0", description: "SCHED_FIFO priority of the recorder (keep it below the chain's)"}
  - let: {name: config, value: "$(find-pkg-share softinduct_ros)/config"}

  - node:
      pkg: softinduct_ros
      exec: plant_sim
      name: plant_sim
      param:
        - {from: "$(var config)/plant_sim.yaml"}
        - {from: "$(var params)"}
        - {name: seed, value: "$(var seed)"}
        - {name: end_mass_kg, value: "$(var end_mass_kg)"}
  - node:
      pkg: softinduct_ros
      exec: ldc1614_reader
      args: "--realtime-priority $(var realtime_priority)"
      name: ldc1614_reader
      param:
        - {from: "$(var config)/ldc1614_reader.yaml"}
        - {from: "$(var params)"}
  - node:
      pkg: softinduct_ros
      exec: joint_estimator
      args: "--realtime-priority $(var realtime_priority)"
      name: joint_estimator
      param:
        - {from: "$(var config)/joint_estimator.yaml"}
        - {from: "$(var calibration)"}
        - {from: "$(var params)"}
  - node:
      pkg: softinduct_ros
      exec: controller
      args: "--realtime-priority $(var realtime_priority)"
      name: controller
      param:
        - {from: "$(var config)/controller.yaml"}
        - {from: "$(var calibration)"}
        - {from: "$(var params)"}
        - {name: bellows.kd, value: "$(var kd)"}
  - node:
      pkg: softinduct_ros
      exec: pneumatics
      args: "--realtime-priority $(var realtime_priority)"
      name: pneumatics
      param:
        - {from: "$(var config)/pneumatics.yaml"}
        - {from: "$(var calibration)"}
        - {from: "$(var params)"}
  - node:
      pkg: softinduct_ros
      exec: reference
      name: reference
      on_exit: shutdown
      param:
        - {from: "$(var config)/reference.yaml"}
        - {from: "$(var params)"}
        - {name: sequence, value: "$(var sequence)"}
        - {name: steps, value: "$(var steps)"}
        - {name: step_duration_s, value: "$(var step_duration_s)"}
  - node:
      pkg: softinduct_ros
      exec: recorder
      args: "--realtime-priority $(var recorder_priority)"
      name: recorder
      param:
        - {from: "$(var config)/recorder.yaml"}
        - {name: output_dir, value: "$(var bag_dir)"}
        - {name: bag_name, value: "$(var bag_name)"}
