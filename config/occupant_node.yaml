# Every parameter of occupant_node with its default (kept equal to seated_occupant/live/parameters.py
# PARAMETER_TABLE by test/live/test_parameters.py). Use with:
#   ros2 run seated_occupant occupant_node --ros-args --params-file config/occupant_node.yaml
# The node name key must match the node's name ("/**" applies to any node, e.g. after __node:=driver).
/**:
  ros__parameters:
    # input message type on `imu`: sensor_msgs/Imu (its linear_acceleration) or geometry_msgs/AccelStamped (its accel.linear); imu, accel_stamped; read-only
    input_type: "imu"
    # what the input measures: an IMU's specific force (REP-145: +9.81 on z when level at rest; gravity is subtracted along the rotated vertical) or kinematic acceleration; specific_force, acceleration; read-only
    input_kind: "specific_force"
    # where the sensor sits: seat_floor (drives the occupant model; floor metrics) or seat_surface (seat metrics only, no model prediction); seat_floor, seat_surface; read-only
    sensor_location: "seat_floor"
    # roll of the sensor frame in the seat-floor frame (x fore, y left, z up) [rad]; [-3.14159, 3.14159]; read-only
    mounting_roll: 0.0
    # pitch of the sensor frame in the seat-floor frame [rad]; [-1.5708, 1.5708]; read-only
    mounting_pitch: 0.0
    # yaw of the sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    mounting_yaw: 0.0
    # frame_id of every output message; any; read-only
    frame_id: "seat_floor"
    # occupant parameter YAML file; empty: the shipped share/seated_occupant/config/occupant_bae_kang_2018.yaml; any; read-only
    occupant_file: ""
    # a sample continues the input stream when its stamp is more than 0 and at most this after the last one (the gap is bridged by a first-order hold); a stream that restarts (see stream_restart_samples) restarts the occupant, the running r.m.s. and the STH window (doses carry on) [s]; [0.001, 10]; read-only
    max_gap_s: 0.1
    # a sample that does not continue the input stream (a stamp behind it, or more than max_gap_s ahead) is held; this many held samples that continue each other restart the stream at the first of them (a pause, a clock jump, a looped replay), fewer are dropped as outliers [samples]; [2, 1000]; read-only
    stream_restart_samples: 10
    # corner of the 3rd-order Butterworth high-pass before the model's double integration of the floor acceleration [Hz]; [0.01, 0.45]; read-only
    highpass_hz: 0.1
    # rate of the uniform grid the metrics and the STH run on; 0: the median rate of the first 64 input intervals [Hz]; [0, 20000]; read-only
    metrics_rate_hz: 0.0
    # ISO 2631-1 running r.m.s.: linear (Eq. 2) or exponential (Eq. 3), tau 1 s; linear, exponential; read-only
    running_rms_method: "linear"
    # length of the sliding window of the live STH estimate [s]; [10, 3600]; read-only
    sth_window_s: 60.0
    # frequency resolution of the STH estimate (Welch segment = 1 / it) [Hz]; [0.05, 2]; read-only
    sth_resolution_hz: 0.25
    # lower edge of the band searched for the STH peak [Hz]; [0, 50]; read-only
    sth_band_low_hz: 0.5
    # upper edge of the band searched for the STH peak and published in the curves [Hz]; [1, 100]; read-only
    sth_band_high_hz: 20.0
    # a bin counts for the STH peak when its coherence exceeds this; [0, 1]; read-only
    sth_coherence_threshold: 0.8
    # 0: each input message is processed as it arrives (the lowest latency); > 0: a wall-clock timer takes what has queued on the inputs every this long and processes it as arrays, for less CPU at up to this much more latency (the input queue depth must hold rate x period messages) [s]; [0, 0.5]; read-only
    processing_period_s: 0.0
    # publish joint states and head/trunk acceleration every Nth input sample [samples]; [1, 10000]; run-time
    publish_every_n_samples: 1
    # comfort metrics every this much input-stamp time [s]; [0.01, 60]; run-time
    metrics_period_s: 0.1
    # live STH estimate every this much input-stamp time [s]; [0.1, 600]; run-time
    sth_update_s: 5.0
    # posture markers every this much input-stamp time [s]; [0.01, 60]; run-time
    marker_period_s: 0.05
    # daily exposure time the A(8) and ISO 2631-5 D_zd projections assume [h]; [0.01, 24]; run-time
    daily_exposure_h: 8.0
    # ISO 2631-5 Annex C occupant for S_d, R and P: sex (its m_z, S_age and Weibull constants); the defaults of the four spinal_* settings are the standard's Annex C worked example (docs/exposure.md section 3); male, female; run-time
    spinal_sex: "male"
    # Annex C b: age at the start of exposure [years]; [0, 150]; run-time
    spinal_start_age_years: 20
    # Annex C n: years of exposure (R sums the ages b ... b + n - 1; the last must keep the ultimate strength above the static stress) [years]; [1, 150]; run-time
    spinal_exposure_years: 20
    # Annex C N: exposure days per year [days]; [1, 366]; run-time
    spinal_days_per_year: 120
    # with a head sensor: a diagnostics WARN while measured / predicted head a_w over the sliding window (sth_window_s) leaves [1 / this, this] on x or z; [1.01, 100]; run-time
    model_check_ratio: 1.5
    # message type on `seat_imu`, the sensor on the seat surface (seat pad; its gyro gives the seat rotations): imu (sensor_msgs/Imu: linear_acceleration, angular_velocity) or accel_stamped (geometry_msgs/AccelStamped: accel.linear, accel.angular); empty: not configured (not subscribed, costs nothing); "", imu, accel_stamped; read-only
    seat_input_type: ""
    # what `seat_imu` measures, as input_kind; specific_force, acceleration; read-only
    seat_input_kind: "specific_force"
    # roll of the `seat_imu` sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    seat_mounting_roll: 0.0
    # pitch of the `seat_imu` sensor frame in the seat-floor frame [rad]; [-1.5708, 1.5708]; read-only
    seat_mounting_pitch: 0.0
    # yaw of the `seat_imu` sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    seat_mounting_yaw: 0.0
    # message type on `backrest_imu`, the sensor on the backrest: imu (sensor_msgs/Imu: linear_acceleration, angular_velocity) or accel_stamped (geometry_msgs/AccelStamped: accel.linear, accel.angular); empty: not configured (not subscribed, costs nothing); "", imu, accel_stamped; read-only
    backrest_input_type: ""
    # what `backrest_imu` measures, as input_kind; specific_force, acceleration; read-only
    backrest_input_kind: "specific_force"
    # roll of the `backrest_imu` sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    backrest_mounting_roll: 0.0
    # pitch of the `backrest_imu` sensor frame in the seat-floor frame [rad]; [-1.5708, 1.5708]; read-only
    backrest_mounting_pitch: 0.0
    # yaw of the `backrest_imu` sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    backrest_mounting_yaw: 0.0
    # message type on `feet_imu`, the sensor on the floor at the feet: imu (sensor_msgs/Imu: linear_acceleration, angular_velocity) or accel_stamped (geometry_msgs/AccelStamped: accel.linear, accel.angular); empty: not configured (not subscribed, costs nothing); "", imu, accel_stamped; read-only
    feet_input_type: ""
    # what `feet_imu` measures, as input_kind; specific_force, acceleration; read-only
    feet_input_kind: "specific_force"
    # roll of the `feet_imu` sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    feet_mounting_roll: 0.0
    # pitch of the `feet_imu` sensor frame in the seat-floor frame [rad]; [-1.5708, 1.5708]; read-only
    feet_mounting_pitch: 0.0
    # yaw of the `feet_imu` sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    feet_mounting_yaw: 0.0
    # message type on `head_imu`, the sensor on the head (bite bar, helmet): head_measured: imu (sensor_msgs/Imu: linear_acceleration, angular_velocity) or accel_stamped (geometry_msgs/AccelStamped: accel.linear, accel.angular); empty: not configured (not subscribed, costs nothing); "", imu, accel_stamped; read-only
    head_input_type: ""
    # what `head_imu` measures, as input_kind; specific_force, acceleration; read-only
    head_input_kind: "specific_force"
    # roll of the `head_imu` sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    head_mounting_roll: 0.0
    # pitch of the `head_imu` sensor frame in the seat-floor frame [rad]; [-1.5708, 1.5708]; read-only
    head_mounting_pitch: 0.0
    # yaw of the `head_imu` sensor frame in the seat-floor frame [rad]; [-3.14159, 3.14159]; read-only
    head_mounting_yaw: 0.0
    # field SEAT: an axis whose floor a_w is below this gives no SEAT (NaN on comfort/seat/seat_factor), not a ratio over sensor noise [m/s^2]; [0, 10]; read-only
    seat_min_floor_rms_mps2: 0.05
    # an extra sensor whose newest stamp is more than this behind the newest stamp of any input is silent (a diagnostics WARN; its outputs pause, the others go on); the merge waits at most this long (stamp time) for a late sensor [s]; [0.01, 60]; read-only
    sensor_timeout_s: 0.5
