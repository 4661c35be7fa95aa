"""A torch network as an MLflow logged model of a run: a torch.export graph with its signature and
input example, listed under the run's "Logged models" and loadable without fbcl's code."""

from __future__ import annotations

import copy
import logging
import time
from typing import Any

log = logging.getLogger(__name__)


def log_torch_model(tracking_uri: str, run_id: str, module: Any, input_example: Any, *, name: str, step: int) -> str:
    """Log ``module`` (a copy, on the CPU, in eval mode) as model ``name`` of run ``run_id`` in the
    store ``tracking_uri``, its metrics at ``step`` linked to it; return its ``models:/m-...`` URI.

    The signature is inferred from ``input_example`` (a float32 batch, stored with the model) and
    the module's output on it. Saved as a torch.export graph ("pt2"), which loads without unpickling.
    """
    t0 = time.perf_counter()
    import mlflow
    import mlflow.pytorch
    import numpy as np
    import torch
    from mlflow.models import infer_signature

    example = np.ascontiguousarray(input_example, dtype=np.float32)
    module = copy.deepcopy(module).cpu().eval()  # the caller's network stays where and as it is
    with torch.no_grad():
        output = module(torch.from_numpy(example)).numpy()
    mlflow.set_tracking_uri(tracking_uri)  # MLflow logs models through its fluent store
    info = mlflow.pytorch.log_model(
        module,
        name=name,
        input_example=example,
        signature=infer_signature(example, output),
        # given, so MLflow does not spend seconds inferring them from the imported modules
        pip_requirements=[f"torch=={torch.__version__}"],
        serialization_format="pt2",
        step=int(step),
        run_id=run_id,  # this run, whatever run is active in the fluent API
    )
    if info.run_id != run_id:
        raise RuntimeError(f"log_model: MLflow logged the model to run {info.run_id}, not {run_id}")
    log.info("logged model %s (%s) of run %s in %.1f s", name, info.model_uri, run_id, time.perf_counter() - t0)
    return str(info.model_uri)
