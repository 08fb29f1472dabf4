# occupant_node default parameters: the paper's model (Muksian & Nash 1974) driven by the
# internal 5 Hz, 1 g seat sinusoid. SI units throughout (REP 103).
#   ros2 run seat_occupant_sim occupant_node --ros-args --params-file config/occupant.yaml
# Every parameter, its range and when a change takes effect: docs/parameters.md.
occupant_node:
  ros__parameters:
    publish_rate_hz: 200.0          # stepping timer and occupant/state rate, Hz
    frame_id: seat
    stepping:
      realtime_priority: 0          # SCHED_FIFO priority of the stepping thread; 10 on a
                                    # vehicle computer (needs CAP_SYS_NICE or ulimit -r)
      wake_rate_hz: 0.0             # 0 wakes for every tick; a divisor of publish_rate_hz
                                    # runs the ticks due since back to back (less CPU)

    model:                          # read by the model core too (load_config_file)
      preset: muksian_nash_1974     # | iso5982_fit | muksian_nash_1974_high_c | muksian_nash_1974_linear
      friction_model: karnopp       # torso-back Coulomb friction: karnopp | tanh | signum
      thorax_anchor: torso          # thoracic viscera hang from: torso | back
      heartbeat:
        enabled: true
      diaphragm:
        enabled: true
      heart_rate_bpm: 75.0          # heart rate when the seat motion is not one tone
    integration:
      method: rk4                   # rk4 | rkgill
      dt: 0.0                       # fixed substep, s; 0 = auto (1e-4 s for karnopp)
      allow_unstable: false         # true: run an explicit dt above the friction limit (marked)
    seat:
      preset: rigid                 # with input.mounting floor: rigid | car_cushion |
                                    # suspension_seat (config/seats) | a seat .yaml

    excitation:
      source: sinusoid              # sinusoid | sweep | random | topic
      frequency_hz: 5.0
      amplitude_g: 1.0              # peak seat acceleration, g (9.80665 m/s^2)
      sweep:
        mode: stepped               # stepped (the paper) | chirp
        start_hz: 1.0
        stop_hz: 30.0
        step_hz: 1.0
        dwell_s: 10.0
        duration_s: 60.0
      random:
        rms_m_s2: 1.0
        band_low_hz: 0.5
        band_high_hz: 20.0
        seed: 0

    input:                          # used when excitation.source is topic
      mounting: seat                # seat (sensor on the seat surface) | floor (its base)
      topic: seat/imu
      type: imu                     # imu (sensor_msgs/Imu) | accel (AccelStamped) |
                                    # accel_cov (AccelWithCovarianceStamped)
      axis: auto                    # auto (gravity direction found) | x y z -x -y -z
      forward_axis: x               # sensor axis that, levelled, is fore-aft (seat_x)
      remove_gravity: true          # accelerometers read +g at rest (REP 145)
      seat_position_m: [0.0, 0.0, 0.0]  # seat pan centre in the sensor's frame, m: [0, 0, 0]
                                    # the sensor is at the seat (docs/seat_motion.md)
      frame_id: ""                  # "" accepts any frame
      delay_s: 0.02                 # model runs this far behind the clock and interpolates
      timeout_s: 0.5                # newest sample older than this: input stale
      stale_policy: zero            # zero (seat at rest) | hold
      max_abs_accel_m_s2: 200.0
      max_future_s: 0.5
      max_rate_hz: 5000.0

    ratios:
      window_s: 2.0
      rate_hz: 10.0
    comfort:
      rate_hz: 1.0
      weighting: Wk
    diagnostics:
      rate_hz: 1.0

    recording:
      enabled: false
      path: ""                      # "" -> bag directory recordings/occupant_<UTC time>/
      max_file_size_mb: 0.0         # bag directory: next split file at this size (0: none)
      max_file_duration_s: 0.0      # bag directory: next split file after this long (0: none)
      chunk_size: 65536
      compression: zstd
