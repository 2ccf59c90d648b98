"""stance_sim.schema: What a controller, the graph and a run are described and measured with: the graph
contract (names, QoS, choices, validators), controller parameters and their checks, presets, the
human sway and EMG reference readers and their shipped data. Imports the physics room only, no
rclpy."""
