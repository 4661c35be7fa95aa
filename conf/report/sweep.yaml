# A parameter sweep of `fbcl train` (e.g. `-m curriculum.p_success=0.9,0.95,0.99 seed=0,1,2`): final
# success per layout, rounds, layouts made, frames and wall time, one row group per value of `by`,
# mean ± std over the group's runs (seeds), each mean with its 95 % bootstrap interval, the pass
# rate over seeds (every layout >= the runs' P_success) with its Wilson interval, the held-out test
# suite when the runs played one, and the learning curves. Every stage in report.runs is pooled.
# Files: sweep.md, sweep.csv, sweep.json, sweep.png, sweep_curves.png (and sweep_failures.csv).
kind: sweep
runs: null                # stage -> [MLflow run ids of fbcl train]
out_dir: null             # null: outputs/reports/sweep/
layouts: null             # null: every layout of the runs' final pass (final/<ENV>/success_rate)
by: [curriculum.p_success]  # the swept params (flattened config keys, as logged); [stage]: by pipeline stage
# Stages of other stored pipelines to add as groups of their own (grouped by `by` within each entry):
# a list of {pipeline: NAME, stage: STAGE, label: null}. Each adds the FINISHED child runs, tagged
# fbcl.stage=STAGE (the newest per job), of the newest parent run of pipeline NAME (tag
# fbcl.pipeline=NAME) in this store and experiment; label names them in the tables (null: NAME/STAGE).
#   fbcl report report=sweep 'report.runs={train:[ID1,ID2]}' 'report.compare=[{pipeline: defaults_study, stage: train}]'
# Refused, before anything is written, when the store has no such pipeline or no finished run of the
# stage. With compare, runs may stay null (a report of stored pipelines only).
compare: []
# stage -> [MLflow run ids of failed jobs] (as runs): the report builds from the finished runs, a
# group without one shows "missing", and the ids are listed under the table and in sweep.json.
failed: null
