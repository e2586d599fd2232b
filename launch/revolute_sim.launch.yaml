# Revolute joint of the seed (Ch V §5.2) in simulation: two antagonistic Smart Braid McKibben
# muscles on a pulley; plant, sensing, estimation, control, safety and recording, each node in
# its own process.
#
#   softinduct launch launch/revolute_sim.launch.yaml [params:=FILE] [steps:=N] ...
#   ros2 launch softinduct_ros revolute_sim.launch.yaml        (on a full ROS 2 install)
#
# Every node reads its own config file (config/<node>.yaml, every parameter documented) and then
# `params` (default config/revolute_sim.yaml), one file with a section per node that holds what
# this use changes; `softinduct experiment revolute` passes a copy with a fitted calibration.
# The launch ends when the reference node has played its sequence (on_exit: shutdown).
launch:
  - arg: {name: params, default: "$(find-pkg-share softinduct_ros)/config/revolute_sim.yaml",
          description: "per-node overrides for this run (sections plant_sim, ldc1614_reader, ...)"}
  - arg: {name: steps, default: "0", description: "reference steps to play (0: all 21)"}
  - arg: {name: step_duration_s, default: "10.0", description: "seconds per reference step"}
  - arg: {name: load_torque_n_m, default: "0.0", description: "external load torque (seed: 0, +-0.65)"}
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
        - {name: load_torque_n_m, value: "$(var load_torque_n_m)"}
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
        - {from: "$(var params)"}
  - node:
      pkg: softinduct_ros
      exec: joint_estimator
      args: "--realtime-priority $(var realtime_priority)"
      name: joint_estimator
      param:
        - {from: "$(var config)/joint_estimator.yaml"}
        - {from: "$(var params)"}
  - node:
      pkg: softinduct_ros
      exec: controller
      args: "--realtime-priority $(var realtime_priority)"
      name: controller
      param:
        - {from: "$(var config)/controller.yaml"}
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
