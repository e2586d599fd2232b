# Continuum manipulator of the seed (Ch V §5.3) in simulation: two Smart Braid McKibben muscles
# bending a flexible spine; plant, sensing, calibration, estimation (Eq 5.11), the rate
# controller (Eqs 5.12-5.16), safety and recording, each node in its own process.
#
#   softinduct launch launch/continuum_sim.launch.yaml [steps:=N] [calibration:=FILE] ...
#   ros2 launch softinduct_ros continuum_sim.launch.yaml        (on a full ROS 2 install)
#
# Every node reads its own config file (config/<node>.yaml, every parameter documented), then
# `calibration` (default config/experiments/continuum.yaml: lengths, Eq 5.11 and Eq 5.13 fitted
# to the simulated braids by `softinduct simulate continuum --calibrate-to`; the seed's Table 5.5
# hardware values do not fit the simulated braids), then `params` (default
# config/continuum_sim.yaml: what this use changes). The launch ends when the reference node has
# played its sequence (on_exit: shutdown). Metrics: softinduct report BAG.
launch:
  - arg: {name: params, default: "$(find-pkg-share softinduct_ros)/config/continuum_sim.yaml",
          description: "per-node overrides for this run (sections plant_sim, ldc1614_reader, ...)"}
  - arg: {name: calibration, default: "$(find-pkg-share softinduct_ros)/config/experiments/continuum.yaml",
          description: "fitted calibration (calibration, joint_estimator, controller sections)"}
  - arg: {name: steps, default: "3", description: "reference steps to play (0: all 21 of the seed protocol)"}
  - arg: {name: step_duration_s, default: "10.0", description: "seconds per reference step (seed: 10)"}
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
      exec: calibration
      args: "--realtime-priority $(var realtime_priority)"
      name: calibration
      param:
        - {from: "$(var config)/calibration.yaml"}
        - {from: "$(var calibration)"}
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
  - node:
      pkg: softinduct_ros
      exec: pneumatics
      args: "--realtime-priority $(var realtime_priority)"
      name: pneumatics
      param:
        - {from: "$(var config)/pneumatics.yaml"}
        - {from: "$(var params)"}
  - node:
      pkg: softinduct_ros
      exec: reference
      name: reference
      on_exit: shutdown
      param:
        - {from: "$(var config)/reference.yaml"}
        - {from: "$(var params)"}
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
