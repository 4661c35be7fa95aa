# @package _global_
# The paper's Table 3 (for a GPU or a long CPU run). Values the paper does not give are marked
# "not in the paper" with the choice made here.
defaults:
  - override /agent: paper     # 1024/512/6, lr 1e-3, γ 0.95, batch 1024, replay 1e6, C = 1000, ε_final 0.1
  - override /mutation: paper  # σ_x = σ_y = 0.1 m (the CPU profile uses mutation=fine)
curriculum:
  n_train: 4                   # N_env^train
  p_success: 0.99              # P_success
  max_rounds: null
  max_wall_s: null
  restart_after: null          # the paper never starts over
  extra_layouts: []            # nor trains in layouts the curriculum did not make
  extra_fraction: 0.0
validation:
  p_success: 0.99
world:
  max_steps: 1000              # T_step
  goal_radius: 0.1             # ε_goal
  reward:
    progress_weight: 100.0     # ω: not in the paper; 100, the pre-study's value with γ 0.95
    immobile: 0.0              # the paper gives no reward for a local minimum (the CPU profile's -100 is off)
agent:
  eps_init: 1.0                # ε_init: not in the paper (Table 3 leaves it blank)
  eps_anneal_frames: 400000    # anneal length: not in the paper
  num_robots: 32               # robots per training world: not in the paper (Webots ran one robot)
  # M_ep = 40 episodes per round of up to T_step = 1000 steps: at most 40,000 frames per round
  frames_per_round: 40000
mutation:
  sigma_n: 8.0                 # σ_n² = 64
  sigma_x: 0.1                 # m: printed σ_x² = 0.1 m², read as a std
  sigma_y: 0.1
  sigma_r: 0.01
robot:                         # the paper's sensor: one ray per sensor (Webots' e-puck), in training and at validation
  sensor_rays: 1
  sensor_aperture: 0.0
  train_sensor_rays: null
  train_sensor_aperture: null
