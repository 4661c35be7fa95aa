# Feedback curriculum (paper V-B, Algorithm 1; docs/curriculum.md): the default. Train a round in
# T_k, validate V1..VN in order up to the first failure; all pass -> done; a failed V passed in an
# earlier round -> retrain in T_k; else -> new T_k+1 made from that V (Algorithm 2), weights kept.
kind: feedback
p_success: ${validation.p_success}  # P_success: a V passes at success rate (fraction of its starts) >= this
# N_train: training layouts at most, T1 included, retrains not counted (the paper's 4 is
# experiment=paper). 30: high enough that the wall budget, not this count, ends a run.
n_train: 30
max_rounds: 50             # rounds (one training round + its validation) at most; null = unlimited
max_frames: null           # env frames (one robot's control step) of training over the run; null = unlimited
# s of wall time over the run (training + validation, resumed parts summed); null = unlimited.
# 1620 stops training three minutes early so the round under way, the final pass on V1..V9 and the
# held-out test pass fit in 30 minutes of the whole process.
max_wall_s: 1620
initial: t1                # T1: a conf/obstacles/ name or a layout file (obstacle-free T1, Fig. 3a)
# Restart ε-greedy exploration at ε_init on a new training layout (the paper does not say). false:
# with a 200k-frame anneal a restart would spend the whole next round acting mostly at random.
restart_exploration: false
# Rounds an attempt may take without passing every V; then the run starts over in T1 with a fresh
# network and an empty replay (decision "restart"; not in the paper), keeping the furthest network
# for the final pass. null = never (the paper). 5: attempts that pass mostly do so within 5
# rounds, and those that miss stall for the rest of the budget (docs/results.md).
restart_after: 5
# Rectangle layouts from round 1 (not in the paper): every round this share of agent.num_robots
# trains in extra_layouts, split evenly, beside the curriculum's layout, so shelf corners in the
# blind arc between the IR rays reach training before V8 fails (docs/results.md).
# Never a validation layout; 0 = off (the paper).
extra_layouts: [mixed_example, warehouse_vertical]
extra_fraction: 0.5         # share of agent.num_robots in extra_layouts, in [0, 1)
# The network the final pass scores (and model/final.pt holds) when a budget ends the run: best =
# the round that got furthest through the ordered validation (also logs last/... for the last
# network), last = the last round's. A "done" run's last network is its furthest.
final_network: best
