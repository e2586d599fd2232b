# reference node: plays a reference sequence on /joint_reference, then ends the process (exit 0).
reference:
  ros__parameters:
    sequence: revolute_protocol       # revolute_protocol (21 steps, ±30°) | bellows_0kg | bellows_9kg | file
    sequence_file: ""                 # YAML steps file for sequence: file
    steps: 0                          # 0: all steps
    repeat: 1                         # the bellows protocol was played 3 times
    step_duration_s: 10.0             # seed protocol: 10 s per step
    joint_names: []                   # empty: the sequence's names (position, or u and v)
    rate_hz: 50.0
    start_delay_s: 0.0
    wait_for_subscribers: 0           # > 0: start once that many subscribers are connected
