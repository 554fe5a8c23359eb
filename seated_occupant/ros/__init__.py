"""The ROS 2 adapter of the live pipeline (the only rclpy importer besides the replay tools)."""
