"""Progress for long work: a tqdm bar on a terminal, a periodic log line (rate, ETA) otherwise."""

from __future__ import annotations

import logging
import sys
import time
from typing import Any

log = logging.getLogger("fbcl.progress")


class Progress:
    def __init__(self, total: int, label: str, unit: str = "it", log_every_s: float = 10.0) -> None:
        self.total, self.label, self.unit = int(total), label, unit
        self.done = 0
        self.start = time.perf_counter()
        self.last_log = self.start
        self.log_every_s = log_every_s
        self.info: dict[str, Any] = {}
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, desc=label, unit=unit, unit_scale=True, leave=False, dynamic_ncols=True)

    def update(self, n: int, **info: Any) -> None:
        self.done += n
        self.info = info
        if self.bar is not None:
            self.bar.update(n)
            if info:
                self.bar.set_postfix(
                    {k: f"{v:.3g}" if isinstance(v, float) else v for k, v in info.items()}, refresh=False
                )
            return
        now = time.perf_counter()
        if now - self.last_log >= self.log_every_s or self.done >= self.total:
            self.last_log = now
            log.info("%s", self.line())

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        extra = " ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in self.info.items())
        return (
            f"{self.label}: {self.done}/{self.total} {self.unit} ({100 * self.done / max(self.total, 1):.0f}%) "
            f"{rate:.0f} {self.unit}/s, ETA {eta:.0f} s {extra}"
        ).rstrip()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
