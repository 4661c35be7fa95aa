# Feedback curriculum (paper V-B, Algorithm 1; docs/curriculum.md): the default. Train a round in
# T_k, validate V1..VN in order up to the first failure; all pass -> done; a failed V passed in an
# earlier round -> retrain in T_k; else -> new T_k+1 made from that V (Algorithm 2), weights kept.
kind: feedback
p_success: ${validation.p_success}  # P_success (Table 3, default from the suite): a V passes at success rate (fraction of its starts) >= this
# N_train: training layouts at most, T1 included, retrains not counted. The paper (Table 3,
# experiment=paper) uses 4. The CPU profile's rounds take about 40 s, so 30 minutes hold some 40
# rounds: 30 layouts leave the wall budget as the one that binds.
n_train: 30
max_rounds: 50             # rounds (one training round + its validation) at most; null = unlimited
max_frames: null           # env frames (one robot's control step) of training over the run; null = unlimited
# seconds of wall time over the run (training + validation, resumed parts summed); null = unlimited.
# The CPU profile's target is every V passed within 30 minutes on 2 cores: 1740 s stops training
# one minute early, so the last round's validation and the final pass (about 15 s) fit in 1800 s.
max_wall_s: 1740
initial: t1                # T1: a conf/obstacles/ name or a layout file (obstacle-free T1, Fig. 3a)
layouts: []                # unused by feedback (its layouts are generated); must stay empty
rounds_per_layout: null    # unused by feedback (kind=fixed only); must stay null
# Restart epsilon-greedy exploration at epsilon_init on a new training layout (the paper does not
# say). false: with ε_init 1 and a 200k-frame anneal, a restart would spend the whole next
# 160k-frame round at ε 0.3-1, mostly acting at random.
restart_exploration: false
# The network the final pass scores (and model/final.pt holds) when a budget ends the run: best =
# the round that got furthest through the ordered validation (most V passed in order, then the
# highest success on the first failed V; also last/... logs the last network's pass), last = the
# last round's. A "done" run's last network is its furthest. Measured (docs/results.md).
final_network: best
# Revisit earlier training layouts (not in the paper): this fraction of agent.num_robots trains in
# earlier layouts of the run, split evenly over at most revisit_layouts of them, drawn at random
# each round from the run seed. The 200 k replay holds 1.25 rounds, so otherwise a long retrain
# in the newest layout trains on it alone while V1..V3 drift. 0 = off (every robot in T_k).
# Measured 0.25 (two 30-minute seeds, session 6): V1 first passed at round 11 and 9 instead of 6
# and 3; mean 0.897 and 0.892 against 0.943 and 0.950 (docs/results.md).
revisit_fraction: 0.0
revisit_layouts: 4         # earlier training layouts per round at most
# Targeted retrain (not in the paper): in the round after a retrain decision (a V passed before
# failed again), this fraction of agent.num_robots trains in the layouts made from that V (at most
# revisit_layouts of them) instead of T_k, and replaces revisit_fraction's draw for that round.
# A V that made no layout (it passed when first reached) leaves every robot in T_k (or
# revisit_fraction's draw, when that is set). 0 = off.
# Measured 0.5 (two 30-minute seeds, session 7): mean 0.932 and 0.880 against the same day's
# defaults' 0.939 and 0.950; the flicker stayed (docs/results.md).
retrain_children_fraction: 0.0
# Extra training layouts (not in the paper): every round this fraction of agent.num_robots trains
# in extra_layouts (split evenly, in order) beside T_k, whatever the curriculum decides; never a
# validation layout. Rectangles otherwise reach training only through a V8 failure after V1-V7
# pass, and nearly every V8/V9 collision of the furthest networks is a rectangle corner
# (docs/results.md).
# 0 = off.
# Measured 0.25 over [mixed_example, warehouse_vertical] (three 30-minute seeds, session 8): mean
# 0.951, 0.968, 0.941 against the defaults' 0.968, 0.939, 0.950 on seeds 0-2; the V8/V9 failures
# stayed corner collisions (docs/results.md).
extra_layouts: []          # conf/obstacles/ names or layout files, e.g. [mixed_example, warehouse_vertical]
extra_fraction: 0.0        # that share of agent.num_robots, in [0, 1); 0 = off
