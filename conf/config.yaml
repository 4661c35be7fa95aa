# fbcl's root config. Every command composes this; override any key from the command line,
# e.g. `fbcl train curriculum.p_success=0.95 seed=3`, or pick a config group: `obstacles=t2`.
defaults:
  - fbcl_schema        # typed schema (fbcl/config): a typo in a file or an override fails here
  - robot: epuck
  - world: arena
  - obstacles: t1
  - validation: paper
  - test: heldout      # held-out layouts, fresh starts and noise the final network plays; test=none: off
  - mutation: fine     # Algorithm 2 with a 1 cm centre jitter; mutation=paper for the paper's 0.1 m
  - agent: dqn
  - curriculum: feedback
  - policy: apf
  - logger: mlflow
  - report: null       # fbcl report's kind: report=table4 | sweep | robustness (conf/report/)
  - experiment: null
  - _self_

suite: validation      # what fbcl validate plays: validation (validation.envs) | test (the held-out suite, test=...)
seed: 0                # run seed (training, exploration, random starts); layouts keep their own
out: null              # result file a command writes: JSON for numbers, PNG for pictures
resume: false
device: cpu
torch_threads: 2

rollout:
  start: null          # [x, y, heading] (m, m, rad) or a list of them
  actions: null        # e.g. [FF, FF, TL]
  max_steps: null      # policy rollouts: steps before stopping (default world.max_steps)

bench:
  robots: [1, 16, 64, 400]
  obstacles: v3
  steps: 200
  warmup: 10
  repeats: 3

hydra:
  job:
    chdir: false
  run:
    dir: outputs/runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
