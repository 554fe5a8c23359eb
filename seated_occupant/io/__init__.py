"""Bag, CSV and signal input/output; ROS-free (rosbags and mcap, no rclpy)."""
