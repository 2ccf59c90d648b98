"""Delayed neural stance controller (feed-forward + muscle-length PD feedback), presets, direct-mode episodes and ROS 2 controller nodes."""
