# Algorithm 2 (paper V-C, Table 3), read as standard deviations (see fbcl/config/mutation.py).
sigma_n: 8.0        # obstacles
sigma_x: 0.1        # m
sigma_y: 0.1        # m
sigma_r: 0.01       # m
max_attempts: 200   # per offending obstacle
min_gap: 0.0        # m
