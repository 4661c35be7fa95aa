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
# The paper's learner is the plain one-step DQN; pinned here so the CPU profile's choices
# (conf/agent/dqn.yaml) do not leak into it.
n_step: 1
advantage_learning: 0.0     # Eq. (3): no action-gap term
ema_decay: 0.0
turn_hysteresis: 0.0         # Q units: the paper's greedy policy is a plain argmax
num_robots: 32
frames_per_batch: 128
updates_per_batch: 32
