"""stance_sim.tools: Offline tools: stance-render, the OpenSim-to-MuJoCo converter (osim) and the
OpenSim oracle used by tests and benchmarks. Imports the physics and schema rooms."""
