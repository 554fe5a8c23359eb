"""Bag and record input/output: CDR encoding, rosbag2 MCAP writing, bag reading, test signals, ISO 8608 roads."""
