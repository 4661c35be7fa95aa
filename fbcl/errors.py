"""Errors fbcl raises for bad input: each message names the key, the value and what is allowed."""


class ConfigError(ValueError):
    """A config value or command-line override that cannot be used."""
