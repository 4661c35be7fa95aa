"""What a run records while it runs: params, tags, metrics and artifacts (files, dicts, text,
figures, the resolved config, JSON lines appended one at a time), and reading them back.

:class:`RunRecords` is the part of :class:`fbcl.tracking.Tracker` that does this; every method is
a no-op while tracking is off (``append_jsonl`` still writes its local file).
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from omegaconf import OmegaConf

from fbcl.errors import ConfigError
from fbcl.tracking.params import MAX_PARAM_VALUE, _plain, resolved_container
from fbcl.tracking.store import MAX_TAG

if TYPE_CHECKING:
    from mlflow import MlflowClient

log = logging.getLogger(__name__)

CONFIG_ARTIFACT = "config/resolved.yaml"


class RunRecords:
    """Params, tags, metrics and artifacts of the run a :class:`fbcl.tracking.Tracker` holds."""

    enabled: bool
    run_id: str | None
    tracking_uri: str | None
    local_dir: Path | None
    resumed: bool
    _client: MlflowClient | None
    _state: str  # new | running | ended
    _container: dict[str, Any]
    _logged_params: dict[str, str]
    _jsonl_ready: set[str]

    def _require(self, read_only: bool = False) -> tuple[MlflowClient, str]:
        """The client and the run id, once the run started."""
        # reading a run back (artifacts, metric steps) is fine after it ended; logging is not
        ok_state = self._state in (("running", "ended") if read_only else ("running",))
        if not ok_state or self._client is None or self.run_id is None:
            raise RuntimeError(f"Tracker: no active run ({self._state}); use `with Tracker(cfg, command) as tracker:`")
        return self._client, self.run_id

    def _artifact_exists(self, client: MlflowClient, run_id: str, artifact_file: str) -> bool:
        parent = str(Path(artifact_file).parent)
        listing = client.list_artifacts(run_id, None if parent == "." else parent)
        return any(f.path == artifact_file and not f.is_dir for f in listing)

    def log_params(self, params: Mapping[str, Any]) -> None:
        """Log params not logged yet. MLflow refuses to change a param, so on resume a key that
        already has a value keeps it (the config hash guarantees they agree where it matters)."""
        if not self.enabled:
            return
        client, run_id = self._require()
        from mlflow.entities import Param

        new: list[Any] = []
        for key, value in params.items():
            text = str(value)[:MAX_PARAM_VALUE]
            if key in self._logged_params:
                if self._logged_params[key] != text:
                    log.debug(
                        "param %s stays %r (now %r): params cannot change in a run", key, self._logged_params[key], text
                    )
                continue
            new.append(Param(key, text))
            self._logged_params[key] = text
        if new:
            client.log_batch(run_id, params=new)  # chunked by MLflow into batches of 100

    def set_tags(self, tags: Mapping[str, Any]) -> None:
        if not self.enabled:
            return
        from mlflow.entities import RunTag

        client, run_id = self._require()
        client.log_batch(run_id, tags=[RunTag(k, str(v)[:MAX_TAG]) for k, v in tags.items()])

    def log_metrics(self, metrics: Mapping[str, Any], step: int) -> None:
        """One batched call; None values are skipped. Use ``last_step`` to never log a step twice."""
        if not self.enabled:
            return
        client, run_id = self._require()
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        batch = []
        for key, value in metrics.items():
            if value is None:
                continue
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise TypeError(f"metric {key!r}: {value!r} is not a number") from None
            batch.append(Metric(key, number, now, int(step)))
        if batch:
            client.log_batch(run_id, metrics=batch)

    def last_step(self, metric_key: str) -> int | None:
        """The highest step logged for ``metric_key`` in this run (None: never, or tracking off)."""
        if not self.enabled:
            return None
        client, run_id = self._require(read_only=True)
        history = client.get_metric_history(run_id, metric_key)
        return max((m.step for m in history), default=None)

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        """Upload a file (or a folder's contents) under ``artifact_path``; same name overwrites."""
        if not self.enabled:
            return
        client, run_id = self._require()
        local = Path(path)
        if not local.exists():
            raise FileNotFoundError(f"log_artifact: no such file or folder {str(local)!r}")
        if local.is_dir():
            client.log_artifacts(run_id, str(local), artifact_path)
        else:
            client.log_artifact(run_id, str(local), artifact_path)

    def log_dict(self, obj: Any, artifact_file: str) -> None:
        """A mapping or list as JSON (``.json``) or YAML (``.yaml``/``.yml``); numpy values are fine."""
        if not self.enabled:
            return
        client, run_id = self._require()
        client.log_dict(run_id, _plain(obj), artifact_file)

    def log_text(self, text: str, artifact_file: str) -> None:
        if not self.enabled:
            return
        client, run_id = self._require()
        client.log_text(run_id, text, artifact_file)

    def log_figure(self, fig: Any, artifact_file: str, **save_kwargs: Any) -> None:
        """A matplotlib (or plotly) figure, e.g. ``"plots/success_per_round.png"``.

        MLflow writes it with ``fig.savefig(tmp, **save_kwargs)``, which needs no pyplot: a plain
        ``Figure`` (:func:`fbcl.figures.new_figure`) is logged as is, and nothing needs closing.
        """
        if not self.enabled:
            return
        client, run_id = self._require()
        client.log_figure(run_id, fig, artifact_file, save_kwargs=save_kwargs or None)

    def log_config(self, cfg: Any = None) -> None:
        """The resolved config (without ``hydra``) as ``config/resolved.yaml``."""
        if not self.enabled:
            return
        container = self._container if cfg is None else resolved_container(cfg)
        self.log_text(OmegaConf.to_yaml(OmegaConf.create(container)), CONFIG_ARTIFACT)

    def append_jsonl(self, record: Mapping[str, Any], artifact_file: str) -> Path:
        """Append one JSON line to ``artifact_file`` and re-upload the whole file.

        The local copy lives at ``local_dir/artifact_file``. Its first use in a Tracker starts it
        from the run's artifact (a resumed run keeps its earlier lines) or empty, so a stale file
        of another run is never appended to. The upload after every line means an interruption
        loses nothing that was appended.
        """
        if self._state != "running" or self.local_dir is None:
            raise RuntimeError("Tracker.append_jsonl: no active run")
        local = self.local_dir / artifact_file
        if artifact_file not in self._jsonl_ready:
            local.parent.mkdir(parents=True, exist_ok=True)
            if not (self.enabled and self.resumed and self._fetch(artifact_file, local)):
                local.write_text("")
            self._jsonl_ready.add(artifact_file)
        line = json.dumps(_plain(dict(record)), ensure_ascii=False)
        with open(local, "a", encoding="utf-8") as fh:
            fh.write(line + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        if self.enabled:
            parent = str(Path(artifact_file).parent)
            client, run_id = self._require()
            client.log_artifact(run_id, str(local), None if parent == "." else parent)
        return local

    def read_jsonl(self, artifact_file: str) -> list[dict[str, Any]]:
        """The records of a JSON-lines artifact of this run ([] when there is none yet)."""
        if artifact_file in self._jsonl_ready and self.local_dir is not None:
            text = (self.local_dir / artifact_file).read_text(encoding="utf-8")
        elif self.enabled:
            with tempfile.TemporaryDirectory() as tmp:
                target = Path(tmp) / Path(artifact_file).name
                if not self._fetch(artifact_file, target):
                    return []
                text = target.read_text(encoding="utf-8")
        else:
            return []
        return [json.loads(line) for line in text.splitlines() if line.strip()]

    def _fetch(self, artifact_file: str, target: Path) -> bool:
        client, run_id = self._require(read_only=True)
        if not self._artifact_exists(client, run_id, artifact_file):
            return False
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copyfile(self.download_artifact(artifact_file, tmp), target)
        return True

    def download_artifact(self, path: str, dst_path: str | Path | None = None) -> Path:
        """A local copy of this run's artifact ``path`` (file or folder)."""
        if not self.enabled:
            raise ConfigError(f"download_artifact({path!r}): MLflow tracking is off (logger.enabled=false)")
        _, run_id = self._require(read_only=True)
        import mlflow.artifacts

        try:
            local = mlflow.artifacts.download_artifacts(
                run_id=run_id,
                artifact_path=path,
                dst_path=None if dst_path is None else str(dst_path),
                tracking_uri=self.tracking_uri,
            )
        except Exception as exc:
            raise FileNotFoundError(f"artifact {path!r} of run {self.run_id}: {exc}") from exc
        return Path(local)
