"""Process-wide settings a command applies once before its work: torch's CPU threads."""

from __future__ import annotations

from fbcl.errors import ConfigError


def check_torch_threads(threads: object) -> int:
    """``torch_threads`` as an int >= 0 (0 = torch's own default), or a clear error."""
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise ConfigError(f"torch_threads: {threads!r} must be an integer >= 0 (0 = torch's default)")
    return threads


def set_torch_threads(threads: object) -> None:
    """torch.set_num_threads(threads) for threads > 0; 0 leaves torch's default."""
    count = check_torch_threads(threads)
    if count > 0:
        import torch

        torch.set_num_threads(count)
