"""Musculoskeletal stance plant: OpenSim-to-MuJoCo model converter, Millard muscles, Hunt-Crossley feet, batched plant and its ROS 2 node."""
