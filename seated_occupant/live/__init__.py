"""The ROS-free live pipeline: settings, output topics, plain output data and the pipeline itself.

``LivePipeline`` (``live.pipeline``) takes stamped seat-floor samples and returns the plain data of every
message to publish; the ROS node (``seated_occupant.ros``) and the offline bag processor both run it.
Nothing here imports rclpy.
"""
