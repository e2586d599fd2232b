# Revolute joint of the seed (Ch V §5.2) in simulation, every node in ONE process: the same
# graph, arguments and parameter files as revolute_sim.launch.yaml, run by the composed
# executable (softinduct_ros.nodes.composed) under the events executor with in-process delivery.
# No message of the graph crosses DDS (the recorder gets each message's bytes in-process); a
# tool in another process (ros2 topic echo, a second recorder) still sees every topic. The
# reader's polls and the plant's ticks run on the spinning thread (composed --periodic executor),
# so each scan reaches the valve command in one call. Measured against the other deployments in
# docs/performance.md: at sensing 500 Hz / control 250 Hz the whole graph takes 0.67-0.77 core
# with no loss, at 1 kHz 0.87-0.98 core with an e2e p99 under 1 ms. The trade-off: the recorder's
# disk writes run on the control loop's thread, so a slow disk delays control (the composed deployment keeps the
# recorder apart; use it, or revolute_sim_composed.launch.yaml, where that matters).
#
#   softinduct launch launch/revolute_sim_all_in_one.launch.yaml [params:=FILE] [steps:=N] ...
#   ros2 launch softinduct_ros revolute_sim_all_in_one.launch.yaml   (on a full ROS 2 install)
#
# Parameter files are keyed by node name (config/<node>.yaml and the sections of `params`); the
# per-run arguments reach their one node through the composed executable's `--param
# NODE:NAME:=VALUE` (a -p name:=value would apply to every node of the process).
launch:
  - arg: {name: params, default: "$(find-pkg-share softinduct_ros)/config/revolute_sim.yaml",
          description: "per-node overrides for this run (sections plant_sim, ldc1614_reader, ...)"}
  - arg: {name: steps, default: "0", description: "reference steps to play (0: all 21)"}
  - arg: {name: step_duration_s, default: "10.0", description: "seconds per reference step"}
  - arg: {name: load_torque_n_m, default: "0.0", description: "external load torque (seed: 0, +-0.65)"}
  - arg: {name: seed, default: "0", description: "plant noise seed"}
  - arg: {name: bag_dir, default: bags, description: "where the recorder writes"}
  - arg: {name: bag_name, default: "", description: "bag folder name (empty: timestamped)"}
  - arg: {name: executor, default: events, description: "executor of the process: events | single"}
  - arg: {name: realtime_priority, default: "0",
          description: "SCHED_FIFO priority 1-99 of the process (0: normal scheduling; needs permission)"}
  - let: {name: config, value: "$(find-pkg-share softinduct_ros)/config"}

  - node:
      pkg: softinduct_ros
      exec: composed
      exec_name: revolute_graph
      on_exit: shutdown
      args: >-
        --nodes plant_sim,ldc1614_reader,calibration,joint_estimator,controller,pneumatics,reference,recorder
        --executor $(var executor) --realtime-priority $(var realtime_priority)
        --param plant_sim:seed:=$(var seed) --param plant_sim:load_torque_n_m:=$(var load_torque_n_m)
        --param reference:steps:=$(var steps) --param reference:step_duration_s:=$(var step_duration_s)
        --param recorder:output_dir:=$(var bag_dir) --param recorder:bag_name:=$(var bag_name)
      param:
        - {from: "$(var config)/plant_sim.yaml"}
        - {from: "$(var config)/ldc1614_reader.yaml"}
        - {from: "$(var config)/calibration.yaml"}
        - {from: "$(var config)/joint_estimator.yaml"}
        - {from: "$(var config)/controller.yaml"}
        - {from: "$(var config)/pneumatics.yaml"}
        - {from: "$(var config)/reference.yaml"}
        - {from: "$(var config)/recorder.yaml"}
        - {from: "$(var params)"}
