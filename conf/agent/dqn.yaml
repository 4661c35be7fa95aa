# fbcl's DQN: a double DQN with 5-step returns and advantage learning, sized to learn on a 2-core
# CPU. Why each value: docs/results.md. Keys not listed keep the schema's default and its comment
# (fbcl/config/agent.py): activation, lr_final, lr_anneal_frames, ema_decay, loss, grad_clip,
# eps_init, keep_replay_across_layouts, progress_memory.
kind: dqn
hidden: [256, 256]          # units per hidden layer
lr: 1.0e-3                  # Adam learning rate
gamma: 0.99                 # discount per 0.1 s step; 0.95 learned far less
batch_size: 256             # transitions per gradient step
replay_size: 200000         # transitions kept (1.25 rounds)
target_update_interval: 500 # C: optimizer steps between hard target copies
double_dqn: true            # the online net picks the bootstrap action, the target net values it
n_step: 5                   # steps per return before bootstrapping (γ^n on the bootstrap)
frame_stack: 3              # states per network input, oldest first (0.1 s apart); the paper's 3
# Greedy play (validation, the final pass) keeps its last turn when the best action turns the other
# way and the kept turn's Q is within this margin of the best's, against dithering TR/TL in front
# of an obstacle. Q units (rewards x reward_scale); 0 = plain argmax (the paper's). Training's
# ε-greedy collection ignores it.
turn_hysteresis: 0.2
# Advantage learning α: targets − α·(max_b Q'(s,b) − Q'(s,a)) widen the gaps between actions,
# which at 0.1 s per step are a few hundredths of a Q value; 0 = plain DQN.
advantage_learning: 0.9
eps_final: 0.1              # ε after annealing (paper Table 3)
eps_anneal_frames: 200000   # env frames of linear annealing from ε 1.0 (1.25 rounds)
reward_scale: 0.01          # rewards x 1/100 for learning (±100 terminal rewards become ±1)
# Gradient updates, not physics, set the pace on a CPU, so more robots give more frames in the
# same wall time at the same update cost.
num_robots: 128             # robots per training world
frames_per_batch: 512       # env frames per collector batch (a multiple of num_robots)
updates_per_batch: 32       # gradient steps per collector batch (1/16 update per frame)
warmup_frames: 2000         # env frames before the first gradient step
frames_per_round: 160000    # env frames per curriculum round
