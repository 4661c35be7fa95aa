# The CPU default: a double DQN with 5-step returns, sized to learn on 2 cores in minutes
# (docs/results.md has the ablations behind each choice marked "measured").
kind: dqn
hidden: [256, 256]          # units per hidden layer
activation: relu
lr: 1.0e-3                  # Adam
# The learning rate falls linearly from lr to lr_final; null = constant lr. Measured 1e-4 (one
# 30-minute seed): V1 steadied at 0.985 without passing, mean 0.952 against 0.950 (docs/results.md).
lr_final: null
lr_anneal_frames: 3000000   # env frames of that fall (a 30-minute run trains 3.5-4.5 M)
gamma: 0.99                 # per 0.1 s step; γ 0.95 learned far less in the pre-study
batch_size: 256             # transitions per gradient step
replay_size: 200000         # transitions
target_update_interval: 500 # C, optimizer steps between hard target updates
double_dqn: true
dueling: false              # Q = V + A - mean(A) heads on a shared trunk
n_step: 5                   # steps per return before bootstrapping (gamma^n on the bootstrap); measured:
                            # 4 rounds, seed 0: mean V1..V9 0.33 (n=1, 8 rounds), 0.54 (3), 0.64 (5), 0.61 (10)
target_update: hard         # hard (copy every target_update_interval steps) | soft (Polyak)
tau: 0.005                  # soft updates: target <- (1 - tau) target + tau online, per optimizer step
ema_decay: 0.0              # per optimizer step: validation plays an EMA of the online weights; 0 = the online
                            # network. Measured 0.999 with the defaults: mean 0.87 against 0.91 (4 rounds, seed 0)
# Advantage learning (Bellemare et al. 2016), α: target − α·(max_b Q'(s,b) − Q'(s,a)) widens the
# gaps between actions, which at 0.1 s per step are a few hundredths of a Q value; 0 = off.
# Measured with world.reward.immobile=-100 (4 rounds, seed 0, mean V1..V9): 0.78 without either,
# 0.78 with α 0.9 alone, 0.04 with the immobile penalty alone, 0.91 with both (docs/results.md).
advantage_learning: 0.9
loss: l2                    # l2 | smooth_l1
grad_clip: 10.0             # max gradient norm, 0 = off
eps_init: 1.0               # ε at the start (the paper does not give ε_init)
eps_final: 0.1              # paper Table 3
eps_anneal_frames: 200000   # env frames of linear annealing (1.25 rounds)
# Ape-X per-robot ε: robot i of N explores with ε^(1 + eps_spread·i/(N − 1)), so at ε 0.1 and a
# spread of 3 the robots range from 0.1 to 1e-4 and a third of them act all but greedily; their
# loops last long enough to be cut as immobile and punished. 0 = one ε for every robot.
# Measured 3 (two 30-minute seeds): the loops went, collisions came; mean 0.929 and 0.897
# against 0.943 and 0.950 (docs/results.md).
eps_spread: 0.0
reward_scale: 0.01          # rewards x 1/100 for learning (±100 terminal rewards become ±1)
# 128 robots, 32 updates per 512 frames: 1/16 update per frame. Updates, not physics, set the pace,
# so 4x the robots gives 4x the frames in about the same wall time; measured (n=5, 4 rounds,
# seed 0): mean 0.64 with 32 robots and 0.25 updates per frame, 0.78 with 128 and 1/16, 0.69 with
# 256 and 1/32.
num_robots: 128             # robots per training world
frames_per_batch: 512       # env frames per collector batch (multiple of num_robots)
updates_per_batch: 32       # gradient steps per batch
warmup_frames: 2000         # frames before the first gradient step
frames_per_round: 160000    # env frames per curriculum round (about 40 s on 2 cores)
keep_replay_across_layouts: true
# Rehearsal against forgetting: this fraction of every batch comes from an archive of the earlier
# training layouts' transitions (a uniform sample of the replay as training leaves each layout, an
# equal share of rehearsal_size per layout); 0 = off. The 200 k replay holds 1.25 rounds, so
# without it a long retrain in one layout trains on that layout alone. Measured 0.25 (two
# 30-minute seeds, session 6, after a session-5 fix of its n-step counts): mean 0.919 and 0.928
# against 0.943 and 0.950; the V1/V2 flicker stayed (docs/results.md).
rehearsal_fraction: 0.0
rehearsal_size: 100000      # transitions archived over all earlier layouts
# Turn hysteresis of the greedy policy (validation, the final pass, rollouts; not ε-greedy
# collection), in Q units (rewards x reward_scale, so a terminal reward is ±1): a robot whose last
# action turned one way (TR, OL right; TL, OR left, from the wheel speeds) keeps it while its Q is
# within this margin of the best action's, when the best one turns the other way. Against the
# TL/TR swing in front of an obstacle that ends episodes immobile. 0 = plain argmax. Measured 0.2
# (two 30-minute seeds beside the defaults, session 7): mean 0.894 and 0.955 against 0.939 and
# 0.950; it removes most immobile episodes, but the curriculum then made other layouts
# (docs/results.md).
turn_hysteresis: 0.0
