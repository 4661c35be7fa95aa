# The CPU default: a double DQN with 5-step returns and advantage learning, sized to learn on
# 2 cores in minutes. Why each value: docs/results.md ("the ablations behind the defaults").
kind: dqn
hidden: [256, 256]          # units per hidden layer
activation: relu            # relu | tanh | elu
lr: 1.0e-3                  # Adam learning rate
lr_final: null              # learning rate reached after lr_anneal_frames (linear fall); null = constant lr
lr_anneal_frames: 3000000   # env frames of that fall (a 30-minute run trains 3.5-4.5 M)
gamma: 0.99                 # discount per 0.1 s step; 0.95 learned far less
batch_size: 256             # transitions per gradient step
replay_size: 200000         # transitions kept (1.25 rounds)
target_update_interval: 500 # C: optimizer steps between hard target copies
double_dqn: true            # the online net picks the bootstrap action, the target net values it
n_step: 5                   # steps per return before bootstrapping (γ^n on the bootstrap); 1 learned slowest
frame_stack: 3              # states per network input, oldest first (0.1 s apart); the paper's 3
ema_decay: 0.0              # per optimizer step: validation plays an EMA of the online weights; 0 = the online net
# Greedy play (validation, the final pass) keeps its last turn when the best action turns the other
# way and the kept turn's Q is within this margin of the best's: against dithering TR/TL in front
# of an obstacle, which ended the later validations as immobile episodes. Q units (rewards x
# reward_scale); 0 = plain argmax (the paper's). Training's ε-greedy collection ignores it.
turn_hysteresis: 0.2
# Advantage learning α (Bellemare et al. 2016): targets − α·(max_b Q'(s,b) − Q'(s,a)) widen the
# gaps between actions, which at 0.1 s per step are a few hundredths of a Q value and flip with
# noise; 0 = plain DQN. Works together with world.reward.immobile.
advantage_learning: 0.9
loss: l2                    # l2 | smooth_l1
grad_clip: 10.0             # max gradient norm; 0 = off
eps_init: 1.0               # ε at the start (the paper does not give ε_init)
eps_final: 0.1              # ε after annealing (paper Table 3)
eps_anneal_frames: 200000   # env frames of linear annealing (1.25 rounds)
reward_scale: 0.01          # rewards x 1/100 for learning (±100 terminal rewards become ±1)
# Updates, not physics, set the pace on 2 cores, so more robots give more frames in the same wall
# time: 128 robots and 32 updates per 512 frames (1/16 update per frame) learned best.
num_robots: 128             # robots per training world
frames_per_batch: 512       # env frames per collector batch (a multiple of num_robots)
updates_per_batch: 32       # gradient steps per collector batch
warmup_frames: 2000         # env frames before the first gradient step
frames_per_round: 160000    # env frames per curriculum round (about 40 s on 2 cores)
keep_replay_across_layouts: true  # a new training layout keeps the replay (false: start it empty)
