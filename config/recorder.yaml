# recorder node (softinduct_ros/nodes/recorder.py): record topics into a rosbag2 MCAP bag.
# ros2 run softinduct_ros recorder --ros-args --params-file config/recorder.yaml
recorder:
  ros__parameters:
    # topics: [/inductance, /pressures]   # record these (with regex also empty: every topic)
    regex: ""                 # also record topics matching this Python regex
    exclude_regex: ""         # never record topics matching this regex
    output_dir: bags          # the bag folder goes here
    bag_name: ""              # "" -> rosbag2_YYYY_MM_DD-HH_MM_SS
    max_bag_size_bytes: 0     # split at this file size [B] (0: never, else >= 1024)
    max_bag_duration_s: 0.0   # split at this file duration [s] (0: never)
    flush_interval_s: 1.0     # longest time data stays in memory [s]; a SIGKILL loses at most this
    compression: true         # zstd-compressed MCAP chunks
    queue_depth: 10000        # subscription keep-last depth (absorbs ~2.5 s at 4 kHz)
    discovery_period_s: 0.5   # how often to look for new topics [s]
    diagnostics_period_s: 1.0 # /diagnostics period [s]
    start_paused: false       # start paused; ~/resume starts writing
