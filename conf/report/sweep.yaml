# A parameter sweep of `fbcl train` (e.g. `-m curriculum.p_success=0.9,0.95,0.99 seed=0,1,2`): final
# success per layout, rounds, layouts made, frames and wall time, one row group per value of `by`,
# mean ± std over the group's runs (seeds). Every stage in report.runs is pooled.
kind: sweep
runs: null                # stage -> [MLflow run ids of fbcl train]
out_dir: null             # null: outputs/reports/sweep/
layouts: null             # null: every layout of the runs' final pass (final/<ENV>/success_rate)
by: [curriculum.p_success]  # the swept params (flattened config keys, as logged); [stage]: by pipeline stage
