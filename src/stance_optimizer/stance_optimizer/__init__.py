"""Variable design for the stance controller: objective posture, u_ff search and CMA-ES gain design, with episode workers over ROS 2 services."""
