# Jobs one after another in the launching process: Hydra's own launcher, the default. Nothing to
# install. A pipeline's stages, and `fbcl train -m ...`, use it unless they name another.
#   fbcl train -m seed=0,1,2 hydra/launcher=basic
# For wall-budgeted training on a small machine: one job at a time gets every core, so a job's
# `curriculum.max_wall_s` trains as many frames as it would alone.
# This file takes the place of Hydra's own hydra/launcher/basic (conf/ comes first on the search
# path) and names the same class; Hydra checks it against that schema (fbcl/__init__.py silences
# the notice).
_target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
