# The paper's Table 3 network and learner (for a GPU or a long CPU run).
defaults:
  - dqn
  - _self_
hidden: [1024, 512]         # "width of each layer 1024 / 512 / 6", depth 3
lr: 1.0e-3
gamma: 0.95
batch_size: 1024
replay_size: 1000000
target_update_interval: 1000  # C
eps_final: 0.1
double_dqn: false           # Eq. (3) is the plain DQN target
