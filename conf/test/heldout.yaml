# The held-out test suite: what every `fbcl train` run's final network plays after its final pass,
# logged as test/<ENV>/success_rate and test/mean_success_rate. The curriculum never sees these
# layouts, starts or noise and never selects on them, so this score says whether the robot learned
# to drive, where the final pass on V1..V9 is a selected score (docs/validation.md).
# Frozen before any tuning of the learner, as V1..V9 are: never change it to suit a result; a new
# test suite is a new file beside this one.
name: heldout
parts:
  # Layouts unlike any validation layout (conf/obstacles/h1.yaml .. h8.yaml, each file says how it
  # was made): H1-H4 and H8 from fbcl's generators with seeds no V uses (a denser scatter, a
  # staggered grid, larger mixed shapes, a vertical warehouse, dense small clutter); H5-H7 written
  # by hand for arrangements V1..V9 lack (dead ends, narrow doorways, long staggered bars).
  # The paper's start protocol with another heading seed.
  - name: unseen
    envs: [h1, h2, h3, h4, h5, h6, h7, h8]
    seed: 11
  # V1..V9 from fresh starts: another heading seed and another start square (inset 0.15 m instead
  # of validation's 0.1 m), so no start is one validation played.
  - name: fresh_starts
    envs: [v1, v2, v3, v4, v5, v6, v7, v8, v9]
    suffix: _FRESH
    seed: 1
    starts:
      inset: 0.15          # m from the walls
  # V layouts that failed most often, under IR and wheel noise (the paper's real robot fell from
  # 99.8 % in simulation to 63 %), from another heading seed.
  - name: noisy
    envs: [v3, v6, v8, v9]
    suffix: _NOISY
    seed: 2
    noise:
      sensor_std: 0.003    # m, Gaussian noise on each IR reading
      wheel_std: 0.008     # m/s, Gaussian noise on each wheel's speed per step
