"""A pipeline's parent run: found by its tags or created once (fbcl.tracking.parents), holding every
job of the pipeline as a child run, its file as an artifact and its reports' files, and ended with
a description that counts each stage's jobs by how they went."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from omegaconf import DictConfig, OmegaConf

from fbcl.console import show

if TYPE_CHECKING:
    from fbcl.pipeline.plan import Job
    from fbcl.pipeline.spec import PipelineSpec

TAG_PIPELINE = "fbcl.pipeline"  # the pipeline's name, on its parent run
PIPELINE_ROLE = "pipeline"
PARENT_LOCK_SUFFIX = ".parent.lock"  # outputs/pipelines/.<name>.parent.lock, beside the pipeline's folder


class ParentRun:
    """The parent-run half of the pipeline runner (it sets the attributes below)."""

    spec: PipelineSpec
    out_dir: Path
    tracking_uri: str
    experiment: str
    code_version: str | None
    jobs: dict[str, list[Job]]
    client: Any
    experiment_id: str | None
    parent_id: str | None

    def store_cfg(self) -> DictConfig:
        raise NotImplementedError

    def start_parent(self) -> None:
        """The pipeline's parent run: the same pipeline (file and overrides) again finds its run, so
        one parent holds all its jobs (fbcl.tracking.parents, as a sweep finds its parent)."""
        from fbcl.tracking.parents import find_or_create_parent
        from fbcl.tracking.provenance import git_commit
        from fbcl.tracking.store import (
            TAG_CODE_VERSION,
            TAG_COMMAND,
            TAG_CONFIG_HASH,
            TAG_DESCRIPTION,
            TAG_GIT_COMMIT,
            TAG_OUTPUT_DIR,
            TAG_ROLE,
            artifact_location,
            client_for,
            ensure_experiment,
        )

        self.client = client_for(self.tracking_uri)
        self.experiment_id = ensure_experiment(
            self.client, self.experiment, artifact_location(self.tracking_uri, self.store_cfg())
        )
        tags = {TAG_ROLE: PIPELINE_ROLE, TAG_PIPELINE: self.spec.name, TAG_CONFIG_HASH: self.spec.spec_hash}
        self.parent_id, created = find_or_create_parent(
            self.client,
            self.experiment_id,
            tags,
            run_name=f"pipeline {self.spec.name}",
            more_tags={
                TAG_COMMAND: "pipeline",
                TAG_GIT_COMMIT: git_commit(),
                TAG_CODE_VERSION: self.code_version or "unknown",
                TAG_OUTPUT_DIR: str(self.out_dir),
                TAG_DESCRIPTION: self.spec.description or f"fbcl pipeline {self.spec.path}",
            },
            lock_file=self.out_dir.with_name(f".{self.spec.name}{PARENT_LOCK_SUFFIX}"),
        )
        if created:
            show(f"[pipeline] {self.spec.name}: MLflow run {self.parent_id}")
        else:
            self.client.update_run(self.parent_id, status="RUNNING")
            self.client.set_tag(self.parent_id, TAG_DESCRIPTION, f"pipeline {self.spec.name}: running again")
            show(f"[pipeline] {self.spec.name}: continuing in MLflow run {self.parent_id}")
        self.client.log_text(
            self.parent_id, OmegaConf.to_yaml(self.spec.config, resolve=False), f"pipeline/{self.spec.path.name}"
        )

    def end_parent(self, status: str, error: str | None = None) -> None:
        """End the parent run with ``status`` and a description counting each stage's jobs by how
        they went; print how to open the experiment's runs table."""
        if self.client is None or self.parent_id is None:
            return
        from fbcl.tracking.server import served_store
        from fbcl.tracking.store import MAX_TAG, TAG_DESCRIPTION, TAG_ERROR, ui_command

        if error:
            self.client.set_tag(self.parent_id, TAG_ERROR, error[:MAX_TAG])
        lines = []
        for stage, jobs in self.jobs.items():
            counts: dict[str, int] = {}
            for j in jobs:
                counts[j.status] = counts.get(j.status, 0) + 1
            lines.append(f"{stage}: " + ", ".join(f"{n} {s}" for s, n in counts.items()))
        summary = f"pipeline {self.spec.name} {status.lower()}: " + "; ".join(lines)
        self.client.set_tag(self.parent_id, TAG_DESCRIPTION, summary[:MAX_TAG])
        self.client.set_terminated(self.parent_id, status)
        # a parallel stage's local server stops with the pipeline: name the store behind it instead
        runs = ui_command(served_store(self.tracking_uri) or self.tracking_uri, self.experiment_id)
        where = f"{status} (experiment {self.experiment!r}), its runs: {runs}"
        show(f"[pipeline] {self.spec.name}: MLflow run {self.parent_id} {where}")

    def log_report_files(self) -> None:
        """The report stages' files on the parent run too, where the pipeline is looked at."""
        if self.client is None or self.parent_id is None or not self.out_dir.is_dir():
            return
        for path in sorted(self.out_dir.iterdir()):
            if path.is_file():
                self.client.log_artifact(self.parent_id, str(path), "report")
