# Re-process a recorded bag: the player publishes its recorded inputs (/inductance, /pressures)
# with their timing, and a calibration + joint_estimator pair computes /actuator_lengths,
# /joint_states and /joint_estimate again, e.g. with a new calibration or filter.
#
#   softinduct launch launch/replay.launch.yaml bag:=bags/<run>/bag [calibration:=FILE] [rate:=2.0]
#   ros2 launch softinduct_ros replay.launch.yaml bag:=...           (on a full ROS 2 install)
#
# Layers for calibration and joint_estimator: config/<node>.yaml, then `calibration` (default
# config/experiments/revolute.yaml, the fit `make run` uses; a run folder's params.yaml holds
# every section of that run), then `recorded_with` (the use file the bag was recorded with:
# channel names, estimator mode; default config/revolute_sim.yaml), then `params` (default
# config/replay.yaml: the player's settings and simulated time). The nodes run on the bag's
# time (player /clock, use_sim_time), so recorded header stamps are current for them. Record
# the output with a recorder alongside if needed. The launch ends when the player has played
# the bag (on_exit: shutdown).
launch:
  - arg: {name: bag, description: "bag folder or .mcap file to replay"}
  - arg: {name: calibration, default: "$(find-pkg-share softinduct_ros)/config/experiments/revolute.yaml",
          description: "calibration to re-process with (calibration, joint_estimator sections)"}
  - arg: {name: recorded_with, default: "$(find-pkg-share softinduct_ros)/config/revolute_sim.yaml",
          description: "the use file of the recording (config/<bed>_sim.yaml or <bed>_hw.yaml)"}
  - arg: {name: params, default: "$(find-pkg-share softinduct_ros)/config/replay.yaml",
          description: "replay settings (player section; use_sim_time of the re-processing nodes)"}
  - arg: {name: rate, default: "1.0", description: "playback speed factor"}
  - arg: {name: topics, default: "[/inductance, /pressures]",
          description: "recorded topics to play (YAML list; the re-computed ones must not be among them)"}
  - arg: {name: realtime_priority, default: "0",
          description: "SCHED_FIFO priority 1-99 of the player and the re-processing nodes (0: normal scheduling; needs permission)"}
  - let: {name: config, value: "$(find-pkg-share softinduct_ros)/config"}

  - node:
      pkg: softinduct_ros
      exec: player
      args: "--realtime-priority $(var realtime_priority)"
      name: player
      on_exit: shutdown
      param:
        - {from: "$(var config)/player.yaml"}
        - {from: "$(var params)"}
        - {name: bag, value: "$(var bag)"}
        - {name: rate, value: "$(var rate)"}
        - {name: topics, value: "$(var topics)"}
  - node:
      pkg: softinduct_ros
      exec: calibration
      args: "--realtime-priority $(var realtime_priority)"
      name: calibration
      param:
        - {from: "$(var config)/calibration.yaml"}
        - {from: "$(var calibration)"}
        - {from: "$(var recorded_with)"}
        - {from: "$(var params)"}
  - node:
      pkg: softinduct_ros
      exec: joint_estimator
      args: "--realtime-priority $(var realtime_priority)"
      name: joint_estimator
      param:
        - {from: "$(var config)/joint_estimator.yaml"}
        - {from: "$(var calibration)"}
        - {from: "$(var recorded_with)"}
        - {from: "$(var params)"}
