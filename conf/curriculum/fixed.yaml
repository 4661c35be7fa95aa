# Fixed curriculum (docs/curriculum.md): the training layouts below in the order given, e.g. the
# paper's T1..T4 (Fig. 3), no generation. Validated every round like feedback; all pass -> done.
kind: fixed
p_success: ${validation.p_success}  # P_success: a V passes at success rate (fraction of its starts) >= this
n_train: 8                 # training layouts at most (listed ones used, retrains not counted); beyond it -> budget
max_rounds: 50             # rounds (one training round + its validation) at most; null = unlimited
max_frames: null           # env frames (one robot's control step) of training over the run; null = unlimited
max_wall_s: null           # s of wall time over the run (training + validation, resumed parts summed); null = unlimited
layouts: [t1, t2, t3, t4]  # training layouts in order: conf/obstacles/ names or layout files
# Rounds in a listed layout before advancing to the next one (an integer >= 1), or null = advance on
# feedback: when a V never passed before fails (a V passed before -> retrain). After the last listed
# layout: retrain in it until done or a budget runs out.
rounds_per_layout: null
restart_exploration: true  # restart ε-greedy exploration at ε_init on advancing: each listed layout is new ground
final_network: best        # best (the furthest-validated round's network) | last; see feedback.yaml
