# No curriculum (the paper's "w/o curriculum" baselines; docs/curriculum.md): every round trains in
# one layout and is validated like feedback; the run ends done when every V passes, else budget
# after max_rounds (the other rounds are recorded as retrain). Same budgets as feedback, to compare.
kind: single
p_success: ${validation.p_success}  # P_success (default from the suite): a V passes at success rate (fraction of its starts) >= this
n_train: 1                 # training layouts: one (no new layouts are ever made)
max_rounds: 50             # rounds (one training round + its validation); null = until all pass or another budget
max_frames: null           # env frames (one robot's control step) of training over the run; null = unlimited
max_wall_s: null           # seconds of wall time over the run (training + validation, resumed parts summed); null = unlimited
initial: t1                # unused by single (see layouts)
layouts: []                # [] = the run's own obstacles (e.g. `curriculum=single obstacles=t4`), or [NAME] / [FILE]
rounds_per_layout: null    # unused by single (kind=fixed only); must stay null
restart_exploration: true  # unused by single (the training layout never changes)
final_network: best         # best (the furthest-validated round's network) | last; see feedback.yaml
revisit_fraction: 0.0      # unused by single (there is no earlier layout); see feedback.yaml
revisit_layouts: 4         # unused by single
retrain_children_fraction: 0.0  # unused by single
extra_layouts: []          # layouts a share of the robots trains in every round; see feedback.yaml
extra_fraction: 0.0        # that share of agent.num_robots, in [0, 1); 0 = off
