# T1: the obstacle-free initial training layout (paper Fig. 3a, phase 1).
name: T1
obstacles: []
