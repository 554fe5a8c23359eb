rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 69990000000
  starting_time:
    nanoseconds_since_epoch: 1767225600000000000
  message_count: 42000
  topics_with_message_count:
    - topic_metadata:
        name: /imu
        type: sensor_msgs/msg/Imu
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 5
            reliability: best_effort
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
      message_count: 7000
    - topic_metadata:
        name: /ground_truth/floor_displacement
        type: geometry_msgs/msg/Vector3Stamped
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_d4829622288cbb443886e7ea94ea5671a3b1be6bab4ad04224432a65f7d7887a
      message_count: 7000
    - topic_metadata:
        name: /ground_truth/floor_velocity
        type: geometry_msgs/msg/Vector3Stamped
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_d4829622288cbb443886e7ea94ea5671a3b1be6bab4ad04224432a65f7d7887a
      message_count: 7000
    - topic_metadata:
        name: /ground_truth/floor_acceleration
        type: geometry_msgs/msg/AccelStamped
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_ef1df9eabae0a708cc049a061ebcddc4e2a5f745730100ba680e086a9698b165
      message_count: 7000
    - topic_metadata:
        name: /ground_truth/road_profile
        type: geometry_msgs/msg/PointStamped
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897
      message_count: 7000
    - topic_metadata:
        name: /vehicle/speed
        type: geometry_msgs/msg/TwistStamped
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64
      message_count: 7000
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - drive_a_to_c_bumps_0.mcap
  files:
    - path: drive_a_to_c_bumps_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1767225600000000000
      duration:
        nanoseconds: 69990000000
      message_count: 42000
  custom_data:
    generator: seated_occupant make_bag
    package_version: "0.1.0"
    signal: drive
    seed: "4"
    rate_hz: "100.0"
    gravity: "true"
    noise_std_mps2: "0.02"
    bias_mps2: "0.01,-0.02,0.03"
    tilt_deg: "1.0,-2.0"
    quarter_car: iri_golden_car
    segments: "600:A:15;600:C:20"
    bumps: "800:40:0.5;1000:-30:0.8"
    options: "{\"amplitude_mm\": null, \"amplitude_mps2\": null, \"band\": [0.01, 10.0], \"bias\": [0.01, -0.02, 0.03], \"bump\": [\"800:40:0.5\", \"1000:-30:0.8\"], \"duration\": 60.0, \"dwell\": 10.0, \"frame_id\": \"imu_link\", \"frequency\": null, \"gd0\": null, \"high_hz\": 20.0, \"low_hz\": 0.5, \"no_gravity\": false, \"noise\": 0.02, \"quarter_car\": \"golden\", \"rate\": 100.0, \"rms\": 1.0, \"road_class\": null, \"seed\": 4, \"segment\": [\"600:A:15\", \"600:C:20\"], \"signal\": \"drive\", \"speed\": 20.0, \"start_hz\": null, \"start_ns\": null, \"step_hz\": 0.1, \"stop_hz\": null, \"tilt\": [1.0, -2.0], \"topic\": \"imu\", \"up_only\": false, \"waviness\": 2.0}"
  ros_distro: jazzy
