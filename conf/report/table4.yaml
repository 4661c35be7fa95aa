# The paper's Table 4 (VI-B): success per validation layout V1..V9 and method, fbcl's numbers and
# the paper's below them, each mean with its 95 % bootstrap interval over seeds and the pass rate
# over seeds (every layout >= P_success) with its Wilson interval; table4.png (the means with their
# intervals beside the paper's) and table4_curves.png (validation success per curriculum round).
# `fbcl report report=table4 'report.runs={apf:[ID],single:[ID,...],proposed:[ID,...]}'`;
# the pipeline runner fills report.runs with the runs of the stages below.
kind: table4
runs: null                # stage -> [MLflow run ids]: apf, single, proposed
out_dir: null             # null: outputs/reports/table4/ (relative to the working directory)
# The rows, in order (then their mean); null: every layout the runs were validated on, in natural
# order (V1..V9 with validation=paper). A run missing one of them is refused.
layouts: null
paper: true               # also the paper's Table 4 (second table, and beside fbcl's in the figure)
columns:
  # APF: `fbcl validate policy=apf validation=paper` (one run; the APF is deterministic)
  - {label: APF, stage: apf, paper: APF}
  # w/o curriculum: `fbcl train curriculum=single obstacles=t1..t4`, seeds; the run's training
  # layout (param obstacles.name) picks its column
  - {label: T1, stage: single, param: obstacles.name, value: T1, paper: T1}
  - {label: T2, stage: single, param: obstacles.name, value: T2, paper: T2}
  - {label: T3, stage: single, param: obstacles.name, value: T3, paper: T3}
  - {label: T4, stage: single, param: obstacles.name, value: T4, paper: T4}
  # the feedback curriculum: `fbcl train` (curriculum=feedback), seeds
  - {label: Proposed, stage: proposed, paper: Proposed}
# Stages of other stored pipelines to add as columns after these: [{pipeline: NAME, stage: STAGE,
# label: null}] (label: the column's header; null: NAME/STAGE; conf/report/sweep.yaml says how the
# runs are found), e.g. 'report.compare=[{pipeline: defaults_study, stage: train, label: Defaults}]'
compare: []
failed: null              # stage -> [MLflow run ids of failed jobs]: listed; a column without a finished run is "missing"
