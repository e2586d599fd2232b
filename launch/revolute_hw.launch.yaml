# Revolute joint of the seed (Ch V §5.2) on real hardware: two Smart Braid McKibben muscles on a
# pulley, an LDC1614 on /dev/i2c-N, an MCP4728 DAC driving analog pressure regulators and an
# ADS1115 reading the pressure transducers (the estimator needs /pressures for the compliance
# compensation of Eq 5.3). No plant: the valves move the real joint.
#
#   softinduct launch launch/revolute_hw.launch.yaml i2c_bus:=1 [calibration:=MINE.yaml] ...
#   ros2 launch softinduct_ros revolute_hw.launch.yaml          (on a full ROS 2 install)
#
# Every node reads its own config file (config/<node>.yaml), then `params` (default
# config/revolute_hw.yaml: the seed's Tables 5.1-5.3 and Eq 4.2 as documented starting points),
# then `calibration` (default: `params` again), the file `softinduct calibrate BAG --preset
# muscle-length -o MINE.yaml` writes for YOUR muscles. The reader and the pneumatics are
# required: when either ends (e.g. no /dev/i2c-N) the whole launch ends, and the pneumatics vents
# the muscles on the way out. The launch also ends when the reference has played its sequence.
launch:
  - arg: {name: params, default: "$(find-pkg-share softinduct_ros)/config/revolute_hw.yaml",
          description: "per-node settings of the hardware (sections ldc1614_reader, pneumatics, ...)"}
  - arg: {name: calibration, default: "$(var params)",
          description: "your fitted calibration (softinduct calibrate ... -o FILE.yaml); default: the seed's values in params"}
  - arg: {name: i2c_bus, default: "1", description: "Linux I2C adapter N of /dev/i2c-N (LDC1614, DAC and ADC)"}
  - arg: {name: steps, default: "0", description: "reference steps to play (0: all 21)"}
  - arg: {name: step_duration_s, default: "10.0", description: "seconds per reference step"}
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
      exec: calibration
      args: "--realtime-priority $(var realtime_priority)"
      name: calibration
      param:
        - {from: "$(var config)/calibration.yaml"}
        - {from: "$(var params)"}
        - {from: "$(var calibration)"}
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
        - {from: "$(var calibration)"}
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
