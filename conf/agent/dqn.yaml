# The CPU default: a double DQN sized to learn on 2 cores in minutes (DESIGN.md pre-study:
# 256x256, batch 256, Adam 1e-3, 8 updates per 32 frames, rewards / 100, γ 0.99).
kind: dqn
hidden: [256, 256]          # units per hidden layer
activation: relu
lr: 1.0e-3                  # Adam
gamma: 0.99                 # per 0.1 s step; γ 0.95 learned far less in the pre-study
batch_size: 256             # transitions per gradient step
replay_size: 200000         # transitions
target_update_interval: 500 # C, optimizer steps between hard target updates
double_dqn: true
dueling: false              # Q = V + A - mean(A) heads on a shared trunk
n_step: 1                   # steps per return before bootstrapping (gamma^n on the bootstrap)
target_update: hard         # hard (copy every target_update_interval steps) | soft (Polyak)
tau: 0.005                  # soft updates: target <- (1 - tau) target + tau online, per optimizer step
loss: l2                    # l2 | smooth_l1
grad_clip: 10.0             # max gradient norm, 0 = off
eps_init: 1.0               # ε at the start (the paper does not give ε_init)
eps_final: 0.1              # paper Table 3
eps_anneal_frames: 50000    # env frames of linear annealing
reward_scale: 0.01          # rewards x 1/100 for learning (±100 terminal rewards become ±1)
num_robots: 32              # robots per training world
frames_per_batch: 128       # env frames per collector batch (multiple of num_robots)
updates_per_batch: 32       # gradient steps per batch: 0.25 updates per frame
warmup_frames: 2000         # frames before the first gradient step
frames_per_round: 40000     # env frames per curriculum round
keep_replay_across_layouts: true
