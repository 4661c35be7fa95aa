"""The DQN checkpoint format, and loading a checkpoint's greedy policy from a file or an MLflow
artifact URI (``runs:/RUN_ID/PATH``).

A checkpoint is ``DQNAgent.state_dict()`` saved with ``torch.save`` (plain tensors and containers,
loaded with ``weights_only=True``): format tag, network sizes, the agent config, the actions' turn
directions (for greedy play's turn hysteresis), the progress memory's spec (None without one), the
online and greedy networks' weights, loss (online + target), optimizer, counters and RNG.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from fbcl.agents.dqn.modules import GreedyPolicy, build_q_network
from fbcl.envs.memory import MEMORY_FEATURES, ProgressMemorySpec
from fbcl.errors import ConfigError
from fbcl.world.robot import STACK_FRAMES

CHECKPOINT_FORMAT = "fbcl-dqn-1"


def checkpoint_frames(state: dict[str, Any]) -> int:
    """States per input stack of a checkpoint's network (agent.frame_stack; 3 before the option)."""
    return int(state["agent_cfg"].get("frame_stack", STACK_FRAMES))


def checkpoint_memory(state: dict[str, Any]) -> ProgressMemorySpec | None:
    """The progress memory a checkpoint's network reads (agent.progress_memory), None without one
    (and in checkpoints from before the option)."""
    memory = state.get("progress_memory")
    return None if memory is None else ProgressMemorySpec(**memory)


def check_compatible(
    state: Any, obs_dim: int | None, n_actions: int, source: str, state_dim: int | None = None
) -> None:
    """A clear error unless ``state`` is an fbcl DQN checkpoint for this observation/action size:
    ``obs_dim`` values per input, or with ``obs_dim=None`` stacks of ``state_dim``-value states, as
    many as the checkpoint's agent.frame_stack (and its progress memory's values, if it has one)."""
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        found = state.get("format") if isinstance(state, dict) else None
        raise ConfigError(f"{source}: not an fbcl DQN checkpoint (format {found!r}, expected {CHECKPOINT_FORMAT!r})")
    if obs_dim is None:
        if state_dim is None:
            raise ValueError("check_compatible: give obs_dim or state_dim")
        obs_dim = state_dim * checkpoint_frames(state) + (MEMORY_FEATURES if state.get("progress_memory") else 0)
    if int(state["obs_dim"]) != obs_dim or int(state["n_actions"]) != n_actions:
        raise ConfigError(
            f"{source}: the checkpoint's network takes {state['obs_dim']} observations and "
            f"gives {state['n_actions']} actions, but this robot has {obs_dim} and {n_actions}"
        )
    if state["agent_cfg"].get("dueling"):
        raise ConfigError(
            f"{source}: the checkpoint has a dueling head, an option fbcl no longer builds "
            f"(measured worse; docs/results.md)"
        )


def local_checkpoint(path_or_uri: str | None, cfg: Any = None) -> Path:
    """A local file for ``path_or_uri``; MLflow URIs are downloaded first."""
    if path_or_uri is None or str(path_or_uri).strip() in ("", "None", "null"):
        raise ConfigError("policy.path: give a checkpoint file or an MLflow URI runs:/RUN_ID/PATH")
    text = str(path_or_uri)
    if "://" in text or text.startswith(("runs:/", "models:/")):
        from fbcl.tracking import resolve_artifact_uri

        return Path(resolve_artifact_uri(text, cfg=cfg, key="policy.path"))
    path = Path(text)
    if not path.is_file():
        raise ConfigError(f"policy.path: checkpoint {text!r} does not exist")
    return path


def load_checkpoint(
    path_or_uri: str, obs_dim: int | None, n_actions: int, cfg: Any = None, state_dim: int | None = None
) -> dict[str, Any]:
    path = local_checkpoint(path_or_uri, cfg)
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for non-checkpoint files
        first = str(exc).splitlines()[0] if str(exc) else ""
        raise ConfigError(
            f"policy.path: {str(path_or_uri)!r} is not a loadable checkpoint ({exc.__class__.__name__}: {first})"
        ) from None
    check_compatible(state, obs_dim, n_actions, source=f"policy.path {str(path_or_uri)!r}", state_dim=state_dim)
    return state


def load_greedy_policy(
    path_or_uri: str,
    obs_dim: int | None,
    n_actions: int,
    device: str = "cpu",
    cfg: Any = None,
    *,
    turn_hysteresis: float | None = None,
    turn_direction: np.ndarray | None = None,
    state_dim: int | None = None,
) -> GreedyPolicy:
    """The greedy policy of a checkpoint, refusing one whose observation or action sizes differ.

    ``cfg`` (optional) supplies the tracking URI for ``runs:/`` URIs (``logger.tracking_uri``).
    ``turn_hysteresis`` (Q units) overrides the checkpoint's own ``agent.turn_hysteresis`` (0 for
    checkpoints from before it); a margin > 0 needs the robot's ``turn_direction``, which the
    checkpoint of an agent built with them carries (given here, it replaces the checkpoint's).
    ``obs_dim=None`` with ``state_dim`` (``RobotSpec.state_dim``) takes the checkpoint's own
    agent.frame_stack, and the policy stacks that many states.
    """
    state = load_checkpoint(path_or_uri, obs_dim, n_actions, cfg, state_dim=state_dim)
    agent_cfg = state["agent_cfg"]
    # checkpoints from before the EMA option hold only the online network, which is what they played
    weights = state["greedy_network"] if "greedy_network" in state else state["q_network"]
    network = build_q_network(
        int(state["obs_dim"]), n_actions, list(agent_cfg["hidden"]), agent_cfg["activation"], weights["0.scale"]
    )
    network.load_state_dict(weights)
    network.eval().to(device)
    margin = float(agent_cfg.get("turn_hysteresis", 0.0)) if turn_hysteresis is None else float(turn_hysteresis)
    if turn_direction is None:
        turn_direction = state.get("turn_direction")  # None in checkpoints saved without them
    if margin > 0 and turn_direction is None:
        raise ConfigError(
            f"policy.path {str(path_or_uri)!r}: a turn hysteresis of {margin} needs the robot's turn directions"
        )
    policy = GreedyPolicy(
        network,
        device,
        margin,
        turn_direction=turn_direction,
        frames=checkpoint_frames(state),
        memory=checkpoint_memory(state),
    )
    policy.name = f"dqn:{path_or_uri}"
    return policy
