# Bellows joint of the seed (Ch VI) on real hardware: four bellows, four inductance circuits on
# one LDC1614 on /dev/i2c-N (L_1a, L_2a, L_3b, L_4b, 100 pF each), an MCP4728 DAC driving the
# four electronic pressure regulators (§6.2: Enfield TR, which close their own pressure loop).
# No plant, no calibration node (the circuits map to orientation directly, Table 6.3).
#
#   softinduct launch launch/bellows_hw.launch.yaml calibration:=MINE.yaml i2c_bus:=1 ...
#   ros2 launch softinduct_ros bellows_hw.launch.yaml calibration:=MINE.yaml
#
# `calibration` is required: the seed publishes no Table 6.3 coefficients, only their errors, so
# there is no seed starting point; fit YOUR joint with `softinduct calibrate BAG --preset
# bellows-orientation -o MINE.yaml`. Every node reads its own config file (config/<node>.yaml),
# then `params` (default config/bellows_hw.yaml: §6.2-6.4 values), then `calibration`. The reader
# and the pneumatics are required: when either ends (e.g. no /dev/i2c-N) the whole launch ends,
# and the pneumatics vents on the way out. For the 9 kg case pass kd:=0.1 sequence:=bellows_9kg.
launch:
  - arg: {name: params, default: "$(find-pkg-share softinduct_ros)/config/bellows_hw.yaml",
          description: "per-node settings of the hardware (sections ldc1614_reader, pneumatics, ...)"}
  - arg: {name: calibration, description: "your orientation calibration (softinduct calibrate ... --preset bellows-orientation -o FILE.yaml)"}
  - arg: {name: i2c_bus, default: "1", description: "Linux I2C adapter N of /dev/i2c-N (LDC1614 and DAC)"}
  - arg: {name: sequence, default: bellows_0kg, description: "reference protocol (§6.4.3)",
          choices: [{value: bellows_0kg}, {value: bellows_9kg}]}
  - arg: {name: steps, default: "3", description: "reference steps to play (0: all ten of the protocol)"}
  - arg: {name: step_duration_s, default: "10.0", description: "seconds per reference step (seed: 10)"}
  - arg: {name: kd, default: "0.0", description: "controller k_d of Eq 6.16 (seed: 0 for 0 kg, 0.1 for 9 kg)"}
  - arg: {name: bag_dir, default: bags, description: "where the recorder writes"}
  - arg: {name: bag_name, default: "", description: "bag folder name (empty: timestamped)"}
  - arg: {name: realtime_priority, default: "0",
          description: "SCHED_FIFO priority 1-99 of the sensing-to-valve nodes (0: normal scheduling; needs permission)"}
  - arg: {name: recorder_priority, default: "0", description: "SCHED_FIFO priority of the recorder (keep it below the chain's)"}
  - let: {name: config, value: "$(find-pkg-share softinduct_ros)/config"}

  - node:
      pkg: softinduct_ros
      exec: ldc1614_reader
      args: "--realtime-priority $(var realtime_priority)"
      name: ldc1614_reader
      on_exit: shutdown
      param:
        - {from: "$(var config)/ldc1614_reader.yaml"}
        - {from: "$(var params)"}
        - {name: i2c_bus, value: "$(var i2c_bus)"}
  - node:
      pkg: softinduct_ros
      exec: joint_estimator
      args: "--realtime-priority $(var realtime_priority)"
      name: joint_estimator
      param:
        - {from: "$(var config)/joint_estimator.yaml"}
        - {from: "$(var params)"}
        - {from: "$(var calibration)"}
  - node:
      pkg: softinduct_ros
      exec: controller
      args: "--realtime-priority $(var realtime_priority)"
      name: controller
      param:
        - {from: "$(var config)/controller.yaml"}
        - {from: "$(var params)"}
        - {name: bellows.kd, value: "$(var kd)"}
  - node:
      pkg: softinduct_ros
      exec: pneumatics
      args: "--realtime-priority $(var realtime_priority)"
      name: pneumatics
      on_exit: shutdown
      param:
        - {from: "$(var config)/pneumatics.yaml"}
        - {from: "$(var params)"}
        - {name: i2c_bus, value: "$(var i2c_bus)"}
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
