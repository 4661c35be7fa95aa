# The blind arc (docs/results.md, "The ablations that shaped the defaults"): the paper's single-ray
# IR sensors miss the rectangle corners and posts that lie between their rays, and V6, V8, V9 stay
# below the bar. This declares the whole measurement, 3 full seeds per row, the feedback curriculum
# on its defaults otherwise:
#   1. which sensor: the paper's single ray (experiment=blind_arc/one_ray), a 3-ray cone over
#      0.77 rad (the gap between the rays at ±0.80 and ±1.57 rad) in training and validation
#      (blind_arc/cone3), the cone read at validation while the training worlds simulate its
#      middle ray (train_ray, as the defaults), and a 5-ray cone over 1.0 rad (blind_arc/cone5);
#   2. levers on that cone: half of the robots in rectangle layouts from round 1, an EMA of the
#      weights against the flicker between rounds, and a turn hysteresis of greedy play against
#      the immobile episodes (agent.turn_hysteresis, on in the defaults; `agent.turn_hysteresis=0`
#      turns it off in the stages measured without it);
#   3. on the cone with the hysteresis: rectangles in training (they turned the corner collisions
#      into immobile episodes, which the hysteresis removes), then with 8 states per network input
#      against the in-place turning cycle that was left, a reward penalty near obstacles from the
#      exact geometry (blind_arc/clearance);
#   4. restarts: a run that has not passed every layout after 5 rounds starts over with a fresh
#      network (curriculum.restart_after), the furthest network kept for the final pass; alone,
#      then with the rectangles (rectangles_restarts: the defaults).
# Stage names are the MLflow stage tags of the runs already stored; finished jobs are found by
# their config hash with `reuse=config` and not run again. One job at a time; killed, the same
# command continues.
#   fbcl pipeline run pipelines/blind_arc.yaml reuse=config
name: blind_arc
description: "The blind arc: 1 ray vs sensor cones, then levers on the default cone; the feedback curriculum, 3 seeds each"

seeds: [0, 1, 2]
launcher: basic         # one job at a time: jobs sharing the cores would train fewer frames in a wall budget

stages:
  # The stages without rectangles in training or restarts turn both off
  # (blind_arc/before_rectangles_restarts, or restart_after=null where the stage trains with
  # rectangles): those are the schema's values, so their config hashes are the stored runs'.
  one_ray:
    command: train
    # the paper's robot: a single ray, in training and validation, and greedy play a plain argmax
    overrides: ["experiment=[blind_arc/one_ray,blind_arc/before_rectangles_restarts]", agent.turn_hysteresis=0]
    sweep: {seed: "${seeds}"}
  cone3:
    command: train
    overrides: ["experiment=[blind_arc/cone3,blind_arc/before_rectangles_restarts]", agent.turn_hysteresis=0]
    sweep: {seed: "${seeds}"}
  train_ray:
    command: train   # the robot reads the 3-ray cone, the training worlds its middle ray; plain argmax
    overrides: [experiment=blind_arc/before_rectangles_restarts, agent.turn_hysteresis=0]
    sweep: {seed: "${seeds}"}
  cone_rectangles:
    command: train
    # half of the robots in rectangle layouts (curriculum.extra_fraction 0.5), no restarts
    overrides: [agent.turn_hysteresis=0, curriculum.restart_after=null]
    sweep: {seed: "${seeds}"}
  cone_ema:
    command: train
    # validation plays an EMA of the weights (ablation/ema), against the flicker after the scored round
    overrides: ["experiment=[ablation/ema,blind_arc/before_rectangles_restarts]", agent.turn_hysteresis=0]
    sweep: {seed: "${seeds}"}
  cone_hysteresis:
    command: train   # the cone read at validation and a turn hysteresis of 0.2 Q units in greedy play
    overrides: [experiment=blind_arc/before_rectangles_restarts]
    sweep: {seed: "${seeds}"}
  hysteresis_rectangles:
    command: train   # half of the robots in rectangle layouts, on the hysteresis
    overrides: [curriculum.restart_after=null]
    sweep: {seed: "${seeds}"}
  stack_rectangles:
    command: train
    # 8 states per network input against the in-place TR/TL cycle, with the rectangles (not adopted)
    overrides: [experiment=blind_arc/stack_rectangles, curriculum.restart_after=null]
    sweep: {seed: "${seeds}"}
  cone_clearance:
    command: train
    overrides: ["experiment=[blind_arc/clearance,blind_arc/before_rectangles_restarts]"]
    sweep: {seed: "${seeds}"}
  restarts:
    command: train
    # a run not done after 5 rounds starts over in T1 with a fresh network, without the rectangles
    overrides: [curriculum.extra_fraction=0, "curriculum.extra_layouts=[]"]
    sweep: {seed: "${seeds}"}
  rectangles_restarts:
    command: train   # the defaults: rectangles in training and restarts
    sweep: {seed: "${seeds}"}
  # a 5-ray cone over 1.0 rad in training and validation, on the cone with the hysteresis
  cone5:
    command: train
    overrides: ["experiment=[blind_arc/cone5,blind_arc/before_rectangles_restarts]"]
    sweep: {seed: "${seeds}"}
  table:
    command: report
    needs: [one_ray, cone3, train_ray, cone_rectangles, cone_ema, cone_hysteresis, hysteresis_rectangles, stack_rectangles, cone_clearance, restarts, rectangles_restarts, cone5]
    overrides: [report=sweep, "report.by=[stage]"]
