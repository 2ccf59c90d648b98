"""stance_sim.ros: ROS 2 plumbing: the plant node, rclpy names and QoS, CDR templates, RViz markers,
stance-topic. Imports the physics and schema rooms."""
