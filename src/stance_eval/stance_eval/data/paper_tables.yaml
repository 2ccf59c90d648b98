# Jiang J, et al. (2016) PLoS ONE 11(9):e0163212 — values transcribed from the paper's
# Tables 3, 4 and 5 (text), per ||u_ff||. tests/test_eval_reference.py checks them against the
# paper text when it is available.
u_ff_norms: [0.89, 2.07, 3.44, 4.00, 5.04, 6.00, 7.00, 8.02]
table3_deviation:   # simulated activation minus range bound (0 = inside), fraction of MVC
  biceps_femoris:        [0.000, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000]
  medial_gastrocnemius:  [0.000, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000]
  lateral_gastrocnemius: [0.000, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000]
  soleus:                [-0.020, 0.000, -0.016, 0.000, -0.005, 0.000, 0.000, 0.000]
  tibialis_anterior:     [-0.005, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000]
  erector_spinae:        [0.000, 0.000, 0.005, 0.014, 0.060, 0.228, 0.103, 0.120]
  rectus_abdominis_1:    [0.000, 0.000, 0.099, 0.101, 0.149, 0.278, 0.196, 0.216]
  rectus_abdominis_2:    [0.000, 0.025, 0.145, 0.137, 0.189, 0.322, 0.217, 0.232]
table3_n_outside: [2, 1, 4, 3, 4, 3, 3, 3]
table4_range_mm:    # max - min over 30-60 s, 1e-3 m
  cop_ap: [0.18, 1.60, 4.51, 15.55, 0.55, 43.33, 0.06, 0.22]
  com_ap: [0.01, 0.26, 0.25, 2.40, 0.18, 1.30, 0.04, 0.11]
table5_correlation:
  hip-knee:   [-0.452, 0.363, -0.458, 0.617, 0.125, -0.927, -0.988, -0.648]
  hip-ankle:  [-0.913, -0.579, -0.902, -0.461, -0.504, -0.876, 0.992, 0.609]
  knee-ankle: [0.768, 0.373, 0.767, 0.061, 0.328, 0.937, -0.985, -0.736]
fig8_attractor: limit cycle for every ||u_ff|| ("the attractor of each ||u_ff|| is a limit cycle")
