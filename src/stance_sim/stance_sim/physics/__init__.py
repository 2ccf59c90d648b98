"""stance_sim.physics: The simulation itself: model loading, Millard muscles, activation, Hunt-Crossley
contact, limit forces, the compiled tick and its numpy reference, the batched Plant, sensing, seeded
noise, timing and the kinematic scene. Imports nothing of ROS and no other room."""
