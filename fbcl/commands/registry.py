"""The commands behind ``fbcl <command>``: each name and the module that implements it.

The module names are literals, loaded with ``importlib.import_module`` by whoever runs a command
(the console script, the pipeline runner); tests/test_layers.py follows them as imports. Naming a
command here imports nothing, so the registry sits below everything that runs commands.
"""

from __future__ import annotations

# The commands a pipeline stage can run (fbcl.pipeline.spec.OUTPUTS says what each exposes): every
# command but ``pipeline`` itself, which runs the pipeline runner.
STAGE_COMMANDS = {
    "train": "fbcl.commands.train",
    "validate": "fbcl.commands.validate",
    "rollout": "fbcl.commands.rollout",
    "layouts": "fbcl.commands.layouts",
    "bench": "fbcl.commands.bench",
    "report": "fbcl.commands.report",
}

# Every command of the console script, in the order ``fbcl --help`` lists them.
COMMANDS = {**STAGE_COMMANDS, "pipeline": "fbcl.commands.pipeline"}
