# Replay of a recorded bag (launch/replay.launch.yaml): the settings that differ from each node's
# own config file (config/<node>.yaml). Loaded last, after the calibration and the recording's
# use file, so it holds only what replaying changes.
player:
  ros__parameters:
    delay_s: 2.0                    # wait for calibration and joint_estimator to connect [s]
    clock_rate_hz: 200.0            # publish /clock with the bag time [Hz] (the nodes run on it)
    progress_period_s: 1.0          # [s]
calibration:
  ros__parameters:
    use_sim_time: true              # the bag's time from the player's /clock: recorded stamps are current
joint_estimator:
  ros__parameters:
    use_sim_time: true              # also makes pressure_timeout_s count bag time
