"""Loading DQN checkpoints from a file or an MLflow artifact URI (``runs:/RUN_ID/PATH``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from fbcl.agents.dqn import GreedyPolicy, build_q_network, check_compatible, greedy_hysteresis
from fbcl.errors import ConfigError

OBS_DIM, N_ACTIONS = 30, 6  # what the e-puck policy sees (3 x [d, θ, ps0..ps7]) and does


def local_checkpoint(path_or_uri: str, cfg: Any = None) -> Path:
    """A local file for ``path_or_uri``; MLflow URIs are downloaded first."""
    if path_or_uri is None or str(path_or_uri).strip() in ("", "None", "null"):
        raise ConfigError("policy.path: give a checkpoint file or an MLflow URI runs:/RUN_ID/PATH")
    text = str(path_or_uri)
    if "://" in text or text.startswith("runs:/") or text.startswith("models:/"):
        from fbcl.tracking import resolve_artifact_uri

        return Path(resolve_artifact_uri(text, cfg=cfg, key="policy.path"))
    path = Path(text)
    if not path.is_file():
        raise ConfigError(f"policy.path: checkpoint {text!r} does not exist")
    return path


def load_checkpoint(path_or_uri: str, obs_dim: int = OBS_DIM, n_actions: int = N_ACTIONS,
                    cfg: Any = None) -> dict[str, Any]:
    path = local_checkpoint(path_or_uri, cfg)
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for non-checkpoint files
        raise ConfigError(f"policy.path: {str(path_or_uri)!r} is not a loadable checkpoint ({exc.__class__.__name__}: "
                          f"{str(exc).splitlines()[0] if str(exc) else ''})") from None
    check_compatible(state, obs_dim, n_actions, source=f"policy.path {str(path_or_uri)!r}")
    return state


def load_greedy_policy(path_or_uri: str, device: str = "cpu", obs_dim: int = OBS_DIM,
                       n_actions: int = N_ACTIONS, cfg: Any = None, turn_hysteresis: float | None = None,
                       turn_direction: Any = None) -> GreedyPolicy:
    """The greedy policy of a checkpoint, refusing one whose observation or action sizes differ.

    ``cfg`` (optional) supplies the tracking URI for ``runs:/`` URIs (``logger.tracking_uri``).
    ``turn_hysteresis``: None = the checkpoint's own ``agent.turn_hysteresis`` (0 for checkpoints
    from before the option), so it plays as its run's validation did; ``turn_direction``
    (``RobotSpec.turn_direction``): None = the one saved in the checkpoint.
    """
    state = load_checkpoint(path_or_uri, obs_dim, n_actions, cfg)
    agent_cfg = state["agent_cfg"]
    # checkpoints before the EMA option hold only the online network, which is what they played
    weights = state.get("greedy_network", state["q_network"])
    scale = weights["0.scale"]
    network = build_q_network(obs_dim, n_actions, list(agent_cfg["hidden"]), agent_cfg["activation"], scale,
                              dueling=bool(agent_cfg.get("dueling", False)))
    network.load_state_dict(weights)
    network.eval().to(device)
    margin = agent_cfg.get("turn_hysteresis", 0.0) if turn_hysteresis is None else turn_hysteresis
    if turn_direction is None:
        turn_direction = state.get("turn_direction")  # the training robot's, saved by DQNAgent
    policy = GreedyPolicy(network, device, hysteresis=greedy_hysteresis(margin, turn_direction))
    policy.name = f"dqn:{path_or_uri}"
    return policy
