"""Artifact URIs as local files: ``runs:/RUN_ID/PATH`` (or any MLflow artifact URI) downloaded from
the configured store, a plain path or ``file:`` URI checked to exist (``policy.path=``, ...)."""

from __future__ import annotations

from pathlib import Path
from typing import Any
from urllib.parse import urlparse
from urllib.request import url2pathname

from fbcl.errors import ConfigError
from fbcl.tracking.store import resolve_tracking_uri


def resolve_artifact_uri(
    uri: str | Path, *, cfg: Any = None, key: str = "path", dst_path: str | Path | None = None
) -> Path:
    """A local file for ``uri``: ``runs:/RUN_ID/PATH`` (or any MLflow artifact URI) is downloaded
    from the tracking store ``cfg`` names; a plain path or ``file:`` URI must exist.

    ``key`` names the config key in error messages (e.g. ``policy.path``).
    """
    text = str(uri)
    parsed = urlparse(text)
    if parsed.scheme == "file":
        path = Path(url2pathname(parsed.path))
    elif len(parsed.scheme) > 1:  # one letter would be a Windows drive
        tracking = resolve_tracking_uri(cfg)
        import mlflow.artifacts

        try:
            local = mlflow.artifacts.download_artifacts(
                artifact_uri=text, tracking_uri=tracking, dst_path=None if dst_path is None else str(dst_path)
            )
        except Exception as exc:
            raise ConfigError(f"{key}: cannot fetch {text!r} from the MLflow store {tracking}: {exc}") from None
        return Path(local)
    else:
        path = Path(text).expanduser()
    if not path.exists():
        raise ConfigError(
            f"{key}: no such file {text!r} (looked for {path.resolve()}); give an existing "
            f"file or an MLflow artifact URI such as runs:/RUN_ID/checkpoints/final.pt"
        )
    return path
