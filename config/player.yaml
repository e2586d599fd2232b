# player node (softinduct_ros/nodes/player.py): publish a bag with its original timing.
# ros2 run softinduct_ros player --ros-args --params-file config/player.yaml -p bag:=bags/<name>
player:
  ros__parameters:
    bag: ""                   # bag folder or .mcap file (required)
    rate: 1.0                 # playback speed factor
    loop: false               # start again at the end
    start_offset_s: 0.0       # skip this much of the bag's start [s]
    duration_s: 0.0           # play only this much after the offset [s] (0: to the end)
    # topics: [/inductance]   # play only these (default: all)
    # remap: ["/inductance:=/replay/inductance"]
    clock_rate_hz: 0.0        # publish /clock with the bag time at this rate [Hz] (0: off)
    delay_s: 0.0              # wait before playing, so subscribers can connect [s]
    start_paused: false       # start paused (~/resume, ~/play_next)
    progress_period_s: 1.0    # progress on /diagnostics and in the log [s]
