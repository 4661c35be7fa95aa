# Uniformly random actions: the floor any learned policy must clear.
kind: random
name: random
seed: null                    # action seed; default the run `seed`
