"""Evaluation of simulated stance: rosbag2 recording and replay, sway, coordination and EMG metrics against human data, reports."""
