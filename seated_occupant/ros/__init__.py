"""ROS 2 adapters (node, conversions, bag playback and recording): the only modules importing rclpy."""
