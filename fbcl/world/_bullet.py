"""pybullet, imported without its "pybullet build time" banner on stdout (it would corrupt piped output)."""

from __future__ import annotations

import ctypes
import os
import sys


def _import_quietly():
    try:
        stdout_fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # no real stdout (e.g. captured): nothing to protect
        import pybullet

        return pybullet
    sys.stdout.flush()
    saved = os.dup(stdout_fd)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, stdout_fd)
        import pybullet

        ctypes.CDLL(None).fflush(None)  # the banner sits in C's stdio buffer: drop it while muted
    finally:
        os.dup2(saved, stdout_fd)
        os.close(saved)
        os.close(devnull)
    return pybullet


pybullet = _import_quietly()
