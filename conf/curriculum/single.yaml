# No curriculum (the paper's "w/o curriculum" baselines; docs/curriculum.md): every round trains in
# one layout and is validated like feedback; the run ends done when every V passes, else budget
# after max_rounds (the other rounds are recorded as retrain). Same budgets as feedback, to compare.
kind: single
p_success: ${validation.p_success}  # P_success: a V passes at success rate (fraction of its starts) >= this
n_train: 1                 # training layouts: one (no new layouts are ever made)
max_rounds: 50             # rounds (one training round + its validation); null = until all pass or another budget
max_frames: null           # env frames (one robot's control step) of training over the run; null = unlimited
max_wall_s: null           # s of wall time over the run (training + validation, resumed parts summed); null = unlimited
layouts: []                # [] = the run's own obstacles (e.g. `curriculum=single obstacles=t4`), or [NAME] / [FILE]
final_network: best        # best (the furthest-validated round's network) | last; see feedback.yaml
