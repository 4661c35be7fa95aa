# A tiny test pass for experiment=smoke: one unseen layout, one validation layout from fresh starts
# under noise, 4 starts each. Not a result.
name: smoke
max_starts: 4
parts:
  - name: unseen
    envs: [h5]
    seed: 11
  - name: fresh_noisy
    envs: [v1]
    suffix: _FRESH_NOISY
    seed: 1
    starts:
      inset: 0.15          # m
    noise:
      sensor_std: 0.003    # m
      wheel_std: 0.008     # m/s
