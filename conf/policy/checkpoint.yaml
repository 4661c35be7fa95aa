# A trained DQN, acting greedily: `policy=checkpoint policy.path=PATH` (a file or runs:/RUN_ID/PATH).
kind: checkpoint
name: null                    # label in results; default the loaded policy's name
path: null                    # required: checkpoint file or MLflow artifact URI runs:/RUN_ID/PATH
device: null                  # torch device; default the top-level `device`
turn_hysteresis: null         # Q units: keep a turn on a near tie (agent.turn_hysteresis); null = the checkpoint's
