# The 2 m x 2 m arena with walls (paper VI-A, Table 3). Origin at the lower-left corner.
name: arena
size: [2.0, 2.0]          # m, [x, y]
goal: [1.0, 1.0]          # m; a layout may override it
goal_radius: 0.1          # m, ε_goal: the robot centre within this distance reaches the goal
dt: 0.1                   # s per step
max_steps: 1000           # T_step: steps before a timeout
wall_thickness: 0.05      # m, walls lie outside [0, size]; touching one is a collision
wall_height: 0.1          # m
circle_tolerance: 1.0e-5  # m, circles become polygons for Bullet's rays within this error
reward:
  goal: 100.0             # on reaching the goal
  collision: -100.0       # on touching an obstacle or a wall
  # ω: reward per metre gained toward the goal, ω·(d_t − d_{t+1}). The paper gives no value;
  # 500 is what learned best in the pre-study (docs/architecture.md; ω = 100 with γ = 0.95 learned little).
  progress_weight: 500.0
  step: -1.0              # every step
  safe_state_bonus: 0.0   # per step with no obstacle in sight; the paper used +5 in T2. Off:
                          # with +5 > −1 per step it pays to wander.
  # On an episode cut as immobile (not in the paper): a local minimum punished as hard as a
  # collision, against the greedy policy's commonest failure (dithering TR/TL in front of an
  # obstacle). Only together with agent.advantage_learning (docs/results.md).
  immobile: -100.0
  # Not in the paper, off: reward lost per step when the body is nearer an obstacle or wall than
  # clearance_margin, clearance_penalty at contact falling linearly to 0 at the margin. From the
  # exact geometry, so it reaches the corners between the IR rays (docs/results.md, "The ablations").
  clearance_penalty: 0.0  # reward per step at contact; 0 = off
  clearance_margin: 0.02  # m of free space from the body
immobile:                 # a "local minimum": truncate when stuck
  window: 150             # W, steps without progress
  min_progress: 0.01      # δ, m of goal distance that counts as progress
noise:
  sensor_std: 0.0         # m, Gaussian noise per IR reading (robustness tests)
  wheel_std: 0.0          # m/s, Gaussian noise per wheel speed per step
start:
  clearance: 0.02         # m, free space around a random start pose
  min_goal_distance: 0.3  # m, random training starts keep this far from the goal
# Give the robots Bullet bodies that follow them (for inspection with a GUI or debug tools).
# Off by default: rays ignore them anyway (collision masks) but are far slower near them
# (docs/benchmarks.md).
sync_robot_bodies: false
