"""``fbcl train``: the curriculum driving DQN training rounds, validation feedback and MLflow records.

Data flows one way: config -> layouts -> world -> env -> collector/agent -> validation ->
curriculum decision -> next layout. The curriculum controller (fbcl.curriculum) is pure logic; this
module does the work it decides and records every step.

Resume: after every round the whole state (controller, network, target, optimizer, replay, RNG,
counters, history, and the furthest-validated round's network as ``best.pt``) is written
atomically to ``outputs/state/<config hash>/``; ``resume=true``
finds the unfinished MLflow run with the same config hash, reloads that state and continues from
the last completed round. A round interrupted midway is replayed from its start (its train/
metric steps are not logged twice: steps at or below the last logged one are skipped).
"""

from __future__ import annotations

import json
import logging
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import torch
from omegaconf import DictConfig

from fbcl.agents.dqn import DQNAgent, check_agent_config, observation_scale
from fbcl.agents.training import train_round
from fbcl.config.tracking import LoggerConfig
from fbcl.curriculum import CurriculumController, retrain_targets, revisit_plan, validate_curriculum_config
from fbcl.curriculum.controller import TrainingLayout, derive_layout_seed, furthest_round
from fbcl.curriculum.revisit import extra_robots
from fbcl.errors import ConfigError
from fbcl.layouts.model import Layout
from fbcl.layouts.resolve import arena_params, layout_from_config, load_layout_file
from fbcl.world.arena import World
from fbcl.world.group import WorldGroup
from fbcl.world.robot import RobotSpec, WorldSpec

log = logging.getLogger(__name__)

STATE_ROOT = Path("outputs") / "state"


@dataclass
class RoundRecord:
    """What one round did, kept for the figures and for catching up records after a resume."""

    round: int
    training_env: str
    frames: int  # run total after the round
    train_frames: int
    train_wall_s: float
    val_wall_s: float
    validated: list[dict[str, Any]]  # [{"env", "success_rate", "collision_rate", ...}]
    decision: dict[str, Any]
    episode_rewards: list[float] = field(default_factory=list)
    train_success_rate: float = 0.0
    revisited: dict[str, int] = field(default_factory=dict)  # earlier layouts trained in: robots each

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class TrainResult:
    run_id: str | None
    rounds: int
    frames: int
    wall_s: float
    final: dict[str, float]
    mean_success_rate: float
    decisions: list[dict[str, Any]]
    training_layouts: list[str]
    checkpoint: str | None
    state_dir: str
    final_round: int = 0  # whose network the final pass scored (curriculum.final_network)
    last: dict[str, float] | None = None  # the last network's full pass, when final_round is not the last
    last_mean_success_rate: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


# ---------------------------------------------------------------------- checks before any work
def extra_training_layouts(cfg: DictConfig, suite: Sequence[Layout]) -> list[Layout]:
    """curriculum.extra_layouts loaded and checked whenever listed; [] when extra_fraction is 0.

    None may be a layout of the validation ``suite``, by the name it declares or by its obstacles
    (a renamed copy), nor share a name with another; with extra_fraction > 0 each must get at
    least one robot.
    """
    from fbcl.layouts.suite import resolve_layout_ref

    cur = cfg.curriculum
    refs = [str(ref) for ref in (cur.get("extra_layouts") or [])]
    layouts = [resolve_layout_ref(ref, **arena_params(cfg)) for ref in refs]
    seen: dict[str, int] = {}
    for i, layout in enumerate(layouts):
        for v in suite:
            if layout.name.upper() == v.name.upper() or layout.obstacles == v.obstacles:
                raise ConfigError(f"curriculum.extra_layouts[{i}]: {refs[i]!r} holds validation layout "
                                  f"{v.name} ({'its name' if layout.name.upper() == v.name.upper() else 'its obstacles'}); "
                                  f"training in it would score the policy on a layout it trained in")
        if layout.name.upper() in seen:
            raise ConfigError(f"curriculum.extra_layouts[{i}]: {refs[i]!r} holds layout {layout.name}, as "
                              f"curriculum.extra_layouts[{seen[layout.name.upper()]}] does; list each layout once")
        seen[layout.name.upper()] = i
    fraction = float(cur.get("extra_fraction", 0.0) or 0.0)
    if fraction <= 0:
        return []
    extra_robots(int(cfg.agent.num_robots), fraction, len(layouts))  # raises if a share is empty
    return layouts


def check_train_config(cfg: DictConfig) -> tuple[list[Layout], RobotSpec]:
    """Every error a run could hit from its config, raised before any simulation or run starts."""
    from fbcl.layouts.suite import available_layouts, load_suite

    check_agent_config(cfg.agent)
    robot = RobotSpec.from_config(cfg.robot)
    WorldSpec.from_config(cfg.world)
    envs = list(cfg.validation.envs or [])
    if not envs:
        raise ConfigError("validation.envs: the validation suite is empty; list at least one layout")
    suite = load_suite(cfg.validation, **arena_params(cfg))
    known = set(available_layouts())
    validate_curriculum_config(cfg.curriculum, envs, known_layouts=known)
    if cfg.curriculum.kind == "single" and not cfg.curriculum.layouts:
        layout_from_config(cfg.obstacles, **arena_params(cfg))  # it must load and pass its checks
    extra_training_layouts(cfg, suite)
    if int(cfg.torch_threads) < 0:
        raise ConfigError(f"torch_threads: {cfg.torch_threads} must be >= 0 (0 = torch's default)")
    every = _train_metrics_every(cfg)
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ConfigError(f"logger.train_metrics_every: {every!r} must be an integer >= 1 (collector batches)")
    return suite, robot


def _train_metrics_every(cfg: DictConfig) -> object:
    default = LoggerConfig.train_metrics_every  # configs without a logger node (tests, notebooks)
    logger = cfg.get("logger")
    return default if logger is None else logger.get("train_metrics_every", default)


def _obstacles_name(cfg: DictConfig) -> str | None:
    if cfg.obstacles.get("file"):
        return str(cfg.obstacles.file)
    return str(cfg.obstacles.name) if cfg.obstacles.get("name") else None


# ---------------------------------------------------------------------- state on disk
class RunState:
    """The resumable state of one training run, one directory per config hash."""

    def __init__(self, directory: Path) -> None:
        self.dir = directory
        self.layouts_dir = directory / "layouts"

    def exists(self) -> bool:
        return (self.dir / "state.json").is_file()

    def save(self, controller: CurriculumController, agent: DQNAgent, history: list[RoundRecord],
             wall_s: float, best: bool = False) -> None:
        """Write everything to a fresh sibling directory, then swap it in (never a torn state).

        ``best``: this round's network is the furthest validated so far; it becomes ``best.pt``
        (otherwise the earlier ``best.pt`` is carried over)."""
        tmp = self.dir.with_name(self.dir.name + ".tmp")
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir(parents=True)
        agent.save(str(tmp / "agent.pt"))
        if best:
            shutil.copy2(tmp / "agent.pt", tmp / "best.pt")
        elif (self.dir / "best.pt").is_file():
            shutil.copy2(self.dir / "best.pt", tmp / "best.pt")
        agent.replay.dumps(str(tmp / "replay"))
        if len(agent.rehearsal):
            torch.save(agent.rehearsal.state_dict(), tmp / "rehearsal.pt")
        if self.layouts_dir.exists():
            shutil.copytree(self.layouts_dir, tmp / "layouts")
        payload = {"controller": controller.state_dict(), "history": [h.to_dict() for h in history],
                   "wall_s": wall_s}
        (tmp / "state.json").write_text(json.dumps(payload))
        old = self.dir.with_name(self.dir.name + ".old")
        if old.exists():
            shutil.rmtree(old)
        if self.dir.exists():
            self.dir.rename(old)
        tmp.rename(self.dir)
        if old.exists():
            shutil.rmtree(old)

    def load(self, controller: CurriculumController, agent: DQNAgent) -> tuple[list[RoundRecord], float]:
        payload = json.loads((self.dir / "state.json").read_text())
        controller.load_state_dict(payload["controller"])
        agent.load_state_dict(torch.load(self.dir / "agent.pt", map_location="cpu", weights_only=True))
        agent.load_replay(str(self.dir / "replay"))
        if (self.dir / "rehearsal.pt").is_file():
            agent.rehearsal.load_state_dict(torch.load(self.dir / "rehearsal.pt", map_location="cpu",
                                                       weights_only=True))
        history = [RoundRecord(**h) for h in payload["history"]]
        return history, float(payload["wall_s"])


# ---------------------------------------------------------------------- the run
class CurriculumTrainer:
    """Runs the curriculum for one config; ``run()`` returns a TrainResult."""

    def __init__(self, cfg: DictConfig, tracker: Any, suite: list[Layout], robot: RobotSpec,
                 stop_after_rounds: int | None = None) -> None:
        self.cfg = cfg
        self.tracker = tracker
        self.suite = suite
        self.suite_by_name = {layout.name: layout for layout in suite}
        self.robot = robot
        self.stop_after_rounds = stop_after_rounds  # tests: simulate an interruption after N rounds
        self.seed = int(cfg.seed)
        world_spec = WorldSpec.from_config(cfg.world)
        self.controller = CurriculumController(cfg.curriculum, list(cfg.validation.envs), run_seed=self.seed,
                                               obstacles=_obstacles_name(cfg))
        torch.manual_seed(self.seed)
        scale = observation_scale(world_spec.max_goal_distance, robot.sensor_range, robot.n_sensors)
        self.agent = DQNAgent(cfg.agent, obs_dim=3 * (2 + robot.n_sensors), n_actions=robot.n_actions,
                              scale=scale, device=str(cfg.device), turn_direction=robot.turn_direction)
        self.state = RunState(STATE_ROOT / tracker.config_hash)
        self.extra_layouts = extra_training_layouts(cfg, suite)
        self.extra_counts = extra_robots(int(cfg.agent.num_robots), float(cfg.curriculum.extra_fraction),
                                         len(self.extra_layouts))
        self.history: list[RoundRecord] = []
        self.wall_before = 0.0  # seconds spent in earlier launches of a resumed run
        self._skip_train_steps_upto = -1

    # -------------------------------------------------------------- layouts
    def training_layout(self) -> Layout:
        return self._load_training_layout(self.controller.current_training_layout)

    def _load_training_layout(self, entry: TrainingLayout) -> Layout:
        if entry.origin == "generated":
            return load_layout_file(entry.path)
        if entry.origin == "run_obstacles":
            return layout_from_config(self.cfg.obstacles, **arena_params(self.cfg))
        from fbcl.layouts.suite import resolve_layout_ref

        return resolve_layout_ref(entry.source, **arena_params(self.cfg))

    def _make_layout(self, decision) -> dict[str, Any]:
        from fbcl.layouts.mutate import mutate_layout
        from fbcl.layouts.render import render_layout_png

        parent = self.suite_by_name[decision.failed_env]
        spec = WorldSpec.from_config(self.cfg.world)
        seed = decision.layout.seed if decision.layout is not None else derive_layout_seed(self.seed, decision.round)
        layout = mutate_layout(parent, int(seed), self.cfg.mutation, name=decision.next_training_env,
                               size=spec.size, goal=parent.goal or spec.goal, goal_radius=spec.goal_radius,
                               robot_radius=self.robot.radius)
        self.state.layouts_dir.mkdir(parents=True, exist_ok=True)
        path = layout.save(self.state.layouts_dir / f"{layout.name}.yaml")
        render_layout_png(layout, path.with_suffix(".png"), title=f"{layout.name} (from {parent.name}, seed {seed})")
        # Keep the layout where the state will live after the atomic swap.
        final_path = (self.state.dir / "layouts" / path.name).resolve()
        self.controller.attach_layout(str(final_path), parent=parent.name, seed=int(seed))
        return {"name": layout.name, "path": path, "png": path.with_suffix(".png")}

    def _extra_shares(self) -> list[tuple[Layout, int]]:
        """[(extra layout, robots)] of curriculum.extra_layouts / extra_fraction; [] when off."""
        return list(zip(self.extra_layouts, self.extra_counts))

    def _revisit_plan(self, round_no: int, n: int) -> tuple[list[tuple[int, int]], str]:
        """[(index into the earlier training layouts, robots)] of ``n`` robots for this round, and
        the option behind it."""
        cur = self.cfg.curriculum
        earlier = self.controller.training_layouts[:-1]
        draw_seed = derive_layout_seed(self.seed, 30_000 + round_no)
        last = self.controller.last_decision
        targets = retrain_targets(last.action if last else None, last.failed_env if last else None,
                                  [t.parent for t in earlier])
        plan = revisit_plan(n, float(cur.retrain_children_fraction), [earlier[i].name for i in targets],
                            int(cur.revisit_layouts), seed=draw_seed)  # [] when off or nothing to target
        if plan:
            return [(targets[i], count) for i, count in plan], \
                f"curriculum.retrain_children_fraction: {last.failed_env} failed again"
        plan = revisit_plan(n, float(cur.revisit_fraction), [t.name for t in earlier], int(cur.revisit_layouts),
                            seed=draw_seed)
        return plan, "curriculum.revisit_fraction"

    def _training_world(self, layout: Layout, round_no: int) -> tuple[World | WorldGroup, dict[str, int]]:
        """The round's training world: every robot in ``layout``, or with curriculum.revisit_fraction
        or retrain_children_fraction a share of them in earlier training layouts (returned as
        {name: robots}), and with curriculum.extra_fraction a share in the extra layouts."""
        extra = self._extra_shares()
        n = int(self.cfg.agent.num_robots) - sum(count for _, count in extra)
        seed = derive_layout_seed(self.seed, 10_000 + round_no)
        earlier = self.controller.training_layouts[:-1]
        plan, why = self._revisit_plan(round_no, n)
        if not plan and not extra:
            return World(self.robot, WorldSpec.from_config(self.cfg.world, goal=layout.goal), layout, n,
                         seed=seed), {}
        shares = [(layout, n - sum(count for _, count in plan))]
        shares += [(self._load_training_layout(earlier[i]), count) for i, count in plan]
        revisited: dict[str, int] = {}
        for share_layout, count in shares[1:]:
            revisited[share_layout.name] = revisited.get(share_layout.name, 0) + count
        shares += extra
        worlds: list[World] = []
        try:
            for share_layout, count in shares:
                spec = WorldSpec.from_config(self.cfg.world, goal=share_layout.goal)
                worlds.append(World(self.robot, spec, share_layout, count))
            group = WorldGroup(worlds, seed=seed)
        except BaseException:
            for w in worlds:
                w.close()
            raise
        parts = [f"{count} in {name} ({why})" for name, count in revisited.items()]
        parts += [f"{count} in {share.name} (curriculum.extra_layouts)" for share, count in extra]
        log.info("round %d: %d robots in %s, %s", round_no, shares[0][1], layout.name, ", ".join(parts))
        return group, revisited

    # -------------------------------------------------------------- budgets
    def _wall(self, start: float) -> float:
        return self.wall_before + (time.perf_counter() - start)

    def _frames_for_round(self) -> int:
        frames = int(self.cfg.agent.frames_per_round)
        max_frames = self.cfg.curriculum.max_frames
        if max_frames is not None:
            frames = min(frames, int(max_frames) - self.agent.counters.frames)
        return max(frames, 0)

    # -------------------------------------------------------------- logging
    def _log_train(self, metrics: dict[str, float], step: int) -> None:
        if step > self._skip_train_steps_upto:
            self.tracker.log_metrics(metrics, step=step)

    def _log_round(self, record: RoundRecord) -> None:
        metrics: dict[str, float] = {"curriculum/round": record.round,
                                     "curriculum/id_train": record.decision["id_train"],
                                     "curriculum/id_val": record.decision["id_val"],
                                     "curriculum/frames": record.frames,
                                     "train/round_success_rate": record.train_success_rate}
        if record.revisited:
            metrics["curriculum/revisit_robots"] = sum(record.revisited.values())
        for entry in record.validated:
            for key in ("success_rate", "collision_rate", "timeout_rate", "immobile_rate"):
                metrics[f"val/{entry['env']}/{key}"] = entry[key]
        self.tracker.log_metrics(metrics, step=record.round)

    def _publish_round(self, record: RoundRecord) -> None:
        """Metrics and artifacts of a saved round; decisions.jsonl is rewritten whole from the
        controller, so each decision appears exactly once however often this runs."""
        self._log_round(record)
        decisions = self.state.dir / "decisions.jsonl"
        decisions.write_text("".join(json.dumps(d.to_record()) + "\n" for d in self.controller.decisions))
        self.tracker.log_artifact(decisions, "curriculum")
        self._log_copy(self.state.dir / "agent.pt", "checkpoints", f"round_{record.round:03d}.pt")
        if record.decision["action"] == "new_env":
            name = record.decision["next_training_env"]
            for suffix in (".yaml", ".png"):
                path = self.state.dir / "layouts" / f"{name}{suffix}"
                if path.is_file():
                    self.tracker.log_artifact(path, "layouts")
        self.tracker.log_dict({"round": record.round, "validated": record.validated},
                              f"validation/round_{record.round:03d}.json")

    def _log_copy(self, path: Path, artifact_dir: str, name: str) -> None:
        """Log ``path`` under ``artifact_dir/name`` (MLflow keeps a file's own name)."""
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            target = Path(tmp) / name
            shutil.copy2(path, target)
            self.tracker.log_artifact(target, artifact_dir)

    # -------------------------------------------------------------- the loop
    def _resume(self) -> None:
        if self.tracker.resumed:
            # Replayed training is deterministic: steps the earlier launch already logged are skipped.
            last_train = self.tracker.last_step("train/epsilon")
            self._skip_train_steps_upto = -1 if last_train is None else int(last_train)
        if not (self.tracker.resumed and self.state.exists()):
            if self.cfg.resume:
                log.info("resume=true: no unfinished run with config hash %s; starting afresh",
                         self.tracker.config_hash)
            if self.state.dir.exists():
                shutil.rmtree(self.state.dir)
            return
        self.history, self.wall_before = self.state.load(self.controller, self.agent)
        last_round = self.tracker.last_step("curriculum/round") or 0
        for record in self.history:  # records the interrupted launch saved but did not publish
            if record.round > last_round:
                self._publish_round(record)
        log.info("resumed run %s at round %d (%d frames, %.0f s so far)", self.tracker.run_id,
                 self.controller.round, self.agent.counters.frames, self.wall_before)

    def run(self) -> TrainResult:
        self._resume()
        if not self.tracker.resumed:
            for layout in self.extra_layouts:  # their obstacle lists, as the tracking contract keeps layouts
                self.tracker.log_text(layout.to_yaml(), f"layouts/extra/{layout.name}.yaml")
        start = time.perf_counter()
        rounds_this_launch = 0
        while not self.controller.is_finished:
            round_no = self.controller.round + 1
            layout = self.training_layout()
            frames = self._frames_for_round()
            t0 = time.perf_counter()
            stop = lambda: self.controller.out_of_budget(self.agent.counters.frames, self._wall(start)) is not None  # noqa: E731
            stats, revisited = None, {}
            if frames > 0:
                world, revisited = self._training_world(layout, round_no)
                stats = train_round(self.agent, world, frames, seed=derive_layout_seed(self.seed, 20_000 + round_no),
                                    on_batch=self._log_train, metrics_every=int(_train_metrics_every(self.cfg)),
                                    label=f"round {round_no} {layout.name}", should_stop=stop)
            train_wall = time.perf_counter() - t0
            t1 = time.perf_counter()
            validated = self._validate_in_order()
            val_wall = time.perf_counter() - t1
            decision = self.controller.decide([(v["env"], v["success_rate"]) for v in validated],
                                              self.agent.counters.frames, self._wall(start))
            if decision.action in ("new_env", "advance"):
                self.agent.archive_layout(layout.name)  # leaving this layout (agent.rehearsal_fraction)
            if decision.action == "new_env":
                self._make_layout(decision)
                decision = self.controller.last_decision
                if self.cfg.curriculum.restart_exploration:
                    self.agent.restart_exploration()
                if not self.cfg.agent.keep_replay_across_layouts:
                    self.agent.clear_replay()
            elif decision.action == "advance" and self.cfg.curriculum.restart_exploration:
                self.agent.restart_exploration()
            record = RoundRecord(round=round_no, training_env=layout.name, frames=self.agent.counters.frames,
                                 train_frames=stats.frames if stats else 0, train_wall_s=train_wall,
                                 val_wall_s=val_wall, validated=validated, decision=decision.to_record(),
                                 episode_rewards=[float(r) for r in (stats.episode_rewards if stats else [])],
                                 train_success_rate=stats.train_success_rate if stats else 0.0,
                                 revisited=revisited)
            self.history.append(record)
            self.state.save(self.controller, self.agent, self.history, self._wall(start),
                            best=self._furthest_round() == round_no)
            self._publish_round(record)
            log.info("round %d in %s: %s -> %s (%s)", round_no, layout.name,
                     ", ".join(f"{v['env']} {v['success_rate']:.3f}" for v in validated), decision.action,
                     decision.reason)
            rounds_this_launch += 1
            if self.stop_after_rounds is not None and rounds_this_launch >= self.stop_after_rounds \
                    and not self.controller.is_finished:
                raise KeyboardInterrupt(f"stopped after {rounds_this_launch} rounds (test hook)")
        return self._finish(start)

    def _validate_in_order(self) -> list[dict[str, Any]]:
        from fbcl.evaluation import evaluate_suite

        order = self.controller.validation_order()
        layouts = [self.suite_by_name[name] for name in order]
        result = evaluate_suite(self.cfg, self.agent.greedy(), layouts=layouts,
                                stop_at_first_failure=self.controller.p_success, keep_trajectories=False)
        return [_summary(r) for r in result.layouts]

    def _furthest_round(self) -> int | None:
        return furthest_round([(h.round, [(v["env"], v["success_rate"]) for v in h.validated])
                               for h in self.history], self.controller.p_success)

    def _final_round(self) -> int:
        """The round whose network the final pass scores (curriculum.final_network)."""
        last = self.controller.round
        if self.cfg.curriculum.get("final_network", "best") == "last" or not (self.state.dir / "best.pt").is_file():
            return last
        furthest = self._furthest_round()
        return last if furthest is None else furthest

    def _final_pass(self, policy: Any, prefix: str, step: int) -> tuple[Any, dict[str, float], float]:
        from fbcl.evaluation import evaluate_suite

        result = evaluate_suite(self.cfg, policy, layouts=self.suite, keep_trajectories=prefix == "final")
        rates = {r.name: r.success_rate for r in result.layouts}
        mean = float(np.mean(list(rates.values())))
        metrics = {f"{prefix}/{name}/success_rate": rate for name, rate in rates.items()}
        metrics[f"{prefix}/mean_success_rate"] = mean
        for r in result.layouts:
            for key in ("collision", "timeout", "immobile"):
                metrics[f"{prefix}/{r.name}/{key}_rate"] = r.rate(key)
        self.tracker.log_metrics(metrics, step=step)
        self.tracker.log_dict(result.to_dict(), f"validation/{prefix}.json")
        return result, rates, mean

    def _finish(self, start: float) -> TrainResult:
        from fbcl.agents.checkpoint import load_greedy_policy

        last_round = self.controller.round
        final_round = self._final_round()
        last_path = self.state.dir / "agent.pt"
        last: dict[str, float] | None = None
        last_mean: float | None = None
        if final_round == last_round:
            final_path, policy = last_path, self.agent.greedy()
        else:
            # A budget ended the run after the network had drifted from its furthest-validated
            # round: score that round's network, and the last one beside it (last/...).
            final_path = self.state.dir / "best.pt"
            policy = load_greedy_policy(str(final_path), device=str(self.cfg.device),
                                        obs_dim=self.agent.obs_dim, n_actions=self.agent.n_actions,
                                        turn_direction=self.robot.turn_direction)
            _, last, last_mean = self._final_pass(self.agent.greedy(), "last", last_round)
            self._log_copy(last_path, "model", "last.pt")
        result, final, mean = self._final_pass(policy, "final", last_round)
        self.tracker.log_metrics({"final/round": final_round}, step=last_round)
        self._log_copy(final_path, "model", "final.pt")
        self._figures(result)
        wall = self._wall(start)
        log.info("final: mean success %.3f over %d layouts with round %d's network after %d rounds, %d frames, "
                 "%.0f s%s", mean, len(final), final_round, last_round, self.agent.counters.frames, wall,
                 "" if last_mean is None else f" (the last network: mean {last_mean:.3f})")
        return TrainResult(run_id=self.tracker.run_id, rounds=last_round,
                           frames=self.agent.counters.frames, wall_s=wall, final=final,
                           mean_success_rate=mean,
                           decisions=[d.to_record() for d in self.controller.decisions],
                           training_layouts=[t.name for t in self.controller.training_layouts],
                           checkpoint=str(final_path), state_dir=str(self.state.dir),
                           final_round=final_round, last=last, last_mean_success_rate=last_mean)

    def _figures(self, result: Any) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from fbcl.evaluation.figures import fig7_layouts, trajectory_figure
        from fbcl.plots import curriculum_graph, reward_curves, success_per_round

        figures = {"plots/success_per_round.png": success_per_round(self.history, self.controller.validation_order()),
                   "plots/reward_curves.png": reward_curves(self.history),
                   "plots/curriculum_graph.png": curriculum_graph(self.history, self.controller.validation_order())}
        figures["plots/trajectories.png"] = trajectory_figure(fig7_layouts(result))
        for name, fig in figures.items():
            self.tracker.log_figure(fig, name)
            plt.close(fig)


def _summary(result: Any) -> dict[str, Any]:
    return {"env": result.name, "success_rate": result.success_rate, "episodes": result.episodes,
            "collision_rate": result.rate("collision"), "timeout_rate": result.rate("timeout"),
            "immobile_rate": result.rate("immobile"), "wall_s": result.wall_s}


def train(cfg: DictConfig, stop_after_rounds: int | None = None) -> TrainResult:
    """Check the config, open the MLflow run, run the curriculum; the plain function tests call."""
    from fbcl.tracking import Tracker

    suite, robot = check_train_config(cfg)
    if int(cfg.torch_threads) > 0:
        torch.set_num_threads(int(cfg.torch_threads))
    with Tracker(cfg, command="train") as tracker:
        trainer = CurriculumTrainer(cfg, tracker, suite, robot, stop_after_rounds=stop_after_rounds)
        result = trainer.run()
    result.ui = tracker.ui_command  # type: ignore[attr-defined]
    return result
