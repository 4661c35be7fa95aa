# Fixed curriculum (docs/curriculum.md): the training layouts below in the order given, e.g. the
# paper's T1..T4 (Fig. 3), no generation. Validated every round like feedback; all pass -> done.
kind: fixed
p_success: ${validation.p_success}  # P_success (default from the suite): a V passes at success rate (fraction of its starts) >= this
n_train: 8                 # training layouts at most (listed ones used, retrains not counted); beyond it -> budget
max_rounds: 50             # rounds (one training round + its validation) at most; null = unlimited
max_frames: null           # env frames (one robot's control step) of training over the run; null = unlimited
max_wall_s: null           # seconds of wall time over the run (training + validation, resumed parts summed); null = unlimited
initial: t1                # unused by fixed (the first listed layout is the first training layout)
layouts: [t1, t2, t3, t4]  # training layouts in order: conf/obstacles/ names or layout files
# Rounds in a listed layout before advancing to the next one (an integer >= 1), or null = advance on
# feedback: when a V never passed before fails (a V passed before -> retrain). After the last listed
# layout: retrain in it until done or a budget runs out.
rounds_per_layout: null
restart_exploration: true  # restart epsilon-greedy exploration at epsilon_init on advancing to the next layout
final_network: best         # best (the furthest-validated round's network) | last; see feedback.yaml
revisit_fraction: 0.0      # share of the robots in earlier listed layouts already trained in; see feedback.yaml
revisit_layouts: 4         # earlier layouts per round at most
retrain_children_fraction: 0.0  # unused by fixed (its listed layouts have no parent V); must be in [0, 1)
extra_layouts: []          # layouts a share of the robots trains in every round; see feedback.yaml
extra_fraction: 0.0        # that share of agent.num_robots, in [0, 1); 0 = off
