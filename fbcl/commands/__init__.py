"""The commands behind ``fbcl <command>``: each a plain ``run(cfg, verb) -> dict``."""
