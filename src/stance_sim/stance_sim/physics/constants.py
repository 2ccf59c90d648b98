"""Constants shared by the muscle, activation and controller models."""

#: Minimum activation and excitation (OpenSim's Millard minimum activation): the activation state,
#: the force model and the controller's excitations are all clipped to [ACTIVATION_MIN, 1].
ACTIVATION_MIN = 0.01
