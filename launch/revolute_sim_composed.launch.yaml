# Revolute joint of the seed (Ch V §5.2) in simulation, composed deployment: the same graph and
# arguments as revolute_sim.launch.yaml, but the sensing-to-valve chain (ldc1614_reader,
# calibration, joint_estimator, controller, pneumatics) runs in ONE process under the events
# executor (softinduct_ros.nodes.composed; docs/performance.md has the measurements).
# plant_sim and reference stay in their own processes because their inline overrides (seed,
# load, steps) would apply to every node of a composed process; the recorder stays apart (under
# its own EventsExecutor) so that a full disk or a slow write never delays the control chain.
#
#   softinduct launch launch/revolute_sim_composed.launch.yaml [params:=FILE] [steps:=N] ...
#   ros2 launch softinduct_ros revolute_sim_composed.launch.yaml   (on a full ROS 2 install)
#
# Parameter files of the composed process are keyed by node name (config/<node>.yaml and the
# sections of `params`); never give it per-node inline parameters (-p applies to all its nodes).
launch:
  - arg: {name: params, default: "$(find-pkg-share softinduct_ros)/config/revolute_sim.yaml",
          description: "per-node overrides for this run (sections plant_sim, ldc1614_reader, ...)"}
  - arg: {name: steps, default: "0", description: "reference steps to play (0: all 21)"}
  - arg: {name: step_duration_s, default: "10.0", description: "seconds per reference step"}
  - arg: {name: load_torque_n_m, default: "0.0", description: "external load torque (seed: 0, +-0.65)"}
  - arg: {name: seed, default: "0", description: "plant noise seed"}
  - arg: {name: bag_dir, default: bags, description: "where the recorder writes"}
  - arg: {name: bag_name, default: "", description: "bag folder name (empty: timestamped)"}
  - arg: {name: executor, default: events, description: "executor of the composed chain: events | single | multi"}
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
      exec: composed
      exec_name: sensing_control
      args: "--nodes ldc1614_reader,calibration,joint_estimator,controller,pneumatics --executor $(var executor) --realtime-priority $(var realtime_priority)"
      param:
        - {from: "$(var config)/ldc1614_reader.yaml"}
        - {from: "$(var config)/calibration.yaml"}
        - {from: "$(var config)/joint_estimator.yaml"}
        - {from: "$(var config)/controller.yaml"}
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
      name: recorder
      args: "--realtime-priority $(var recorder_priority)"
      param:
        - {from: "$(var config)/recorder.yaml"}
        - {name: output_dir, value: "$(var bag_dir)"}
        - {name: bag_name, value: "$(var bag_name)"}
