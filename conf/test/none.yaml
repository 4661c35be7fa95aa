# No test pass: `fbcl train test=none` ends with the final pass on the validation suite only.
name: none
parts: []
