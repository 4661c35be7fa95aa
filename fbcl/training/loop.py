"""The training run: the curriculum (Algorithm 1) driving DQN rounds, validation feedback and records.

Each round: train in T_k (:func:`fbcl.training.collect.train_round`), validate V_1..V_N in order up
to the first failure, let the controller (fbcl.curriculum, pure logic) decide, do what it decided
(Algorithm 2 makes T_k+1 from the failed V), save the state, publish the round. The run ends when
every V passes or a budget runs out, with a full pass over the suite.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig

from fbcl.agents.dqn import DQNAgent, GreedyPolicy, load_greedy_policy
from fbcl.curriculum import CurriculumController, Decision, derive_layout_seed, furthest_round
from fbcl.curriculum.records import TrainingLayout
from fbcl.envs.memory import memory_spec
from fbcl.evaluation import evaluate_suite
from fbcl.evaluation.held_out import evaluate_test_suite
from fbcl.evaluation.results import SuiteResult
from fbcl.layouts.model import Layout
from fbcl.layouts.resolve import arena_params, layout_from_config, load_layout_file
from fbcl.layouts.suite import resolve_layout_ref
from fbcl.training.checks import TrainSetup
from fbcl.training.collect import RoundStats, train_round
from fbcl.training.publish import RunPublisher
from fbcl.training.state import STATE_ROOT, RoundRecord, RunState
from fbcl.training.worlds import TrainingWorlds
from fbcl.world.robot import RobotSpec

log = logging.getLogger(__name__)

# Seeds of a round's random streams, derived from the run seed and the round (never the layout's
# own seed): the training starts, the collector's env, and Algorithm 2's mutation; and of each
# restart's fresh network (attempt 1 keeps torch.manual_seed(seed), as before restarts existed).
_WORLD_SEED, _COLLECTOR_SEED, _ATTEMPT_SEED = 10_000, 20_000, 30_000

RoundCallback = Callable[[RoundRecord], None]


@dataclass
class TrainResult:
    run_id: str | None
    rounds: int
    frames: int
    wall_s: float
    final: dict[str, float]  # success rate per validation layout, final pass
    mean_success_rate: float
    decisions: list[dict[str, Any]]
    training_layouts: list[str]
    checkpoint: str | None  # the final network's file in the run state
    state_dir: str
    final_round: int = 0  # whose network the final pass scored (curriculum.final_network)
    last: dict[str, float] | None = None  # the last network's full pass, when final_round is not the last
    last_mean_success_rate: float | None = None
    ui: str | None = None  # the command that opens the MLflow UI on the run's store
    model_uri: str | None = None  # the final network as an MLflow model (models:/m-...), if logged
    attempts: int = 1  # curriculum.restart_after: the attempts the run took (1 = it never restarted)
    test: dict[str, float] | None = None  # success rate per held-out test entry (cfg.test); None for test=none
    test_mean_success_rate: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _obstacles_name(cfg: DictConfig) -> str | None:
    if cfg.obstacles.file:
        return str(cfg.obstacles.file)
    return str(cfg.obstacles.name) if cfg.obstacles.name else None


class CurriculumTrainer:
    """Runs the curriculum for one checked config; ``run()`` returns a TrainResult.

    ``on_round(record)``, when given, is called after each round is saved and published (progress
    displays, notebooks; an exception raised there stops the run as an interrupt would, and the
    run resumes from that round with ``resume=true``).
    """

    def __init__(self, cfg: DictConfig, setup: TrainSetup, tracker: Any, on_round: RoundCallback | None = None) -> None:
        self.cfg = cfg
        self.setup = setup
        self.tracker = tracker
        self.on_round = on_round
        self.seed = int(cfg.seed)
        self.suite_by_name = {layout.name: layout for layout in setup.suite}
        self.controller = CurriculumController(
            setup.curriculum, list(cfg.validation.envs), run_seed=self.seed, obstacles=_obstacles_name(cfg)
        )
        robot = setup.robot
        self.agent = self._new_agent(torch_seed=self.seed)
        if setup.train_robot is not robot:
            log.info(
                "training worlds read %s per sensor; validation and the final pass read the robot's %s",
                _cone(setup.train_robot),
                _cone(robot),
            )
        self.worlds = TrainingWorlds(
            setup.train_robot, cfg.world, setup.agent.num_robots, setup.extra_layouts, setup.curriculum.extra_fraction
        )
        self.state = RunState(STATE_ROOT / tracker.config_hash)
        self.publish = RunPublisher(tracker, self.state)
        self.history: list[RoundRecord] = []
        self.wall_before = 0.0  # seconds spent in earlier launches of a resumed run

    # -------------------------------------------------------------- Algorithm 1
    def run(self) -> TrainResult:
        self._start_or_resume()
        start = time.perf_counter()
        while not self.controller.is_finished:
            round_no = self.controller.round + 1
            if (last := self.controller.last_decision) is not None and last.action == "restart":
                # here, not when deciding: the round's records (checkpoints/round_NNN.pt, best.pt)
                # keep the network it validated, and a resumed run makes the same fresh one
                self._fresh_agent(self.controller.attempt)
            layout = self._load(self.controller.current_training_layout)
            t0 = time.perf_counter()
            stats = self._train(layout, round_no, start)  # a round in T_k
            t1 = time.perf_counter()
            validated = self._validate_in_order()  # V_1..V_N up to the first failure
            t2 = time.perf_counter()
            decision = self.controller.decide(
                [(v["env"], v["success_rate"]) for v in validated], self.agent.counters.frames, self._wall(start)
            )
            decision = self._carry_out(decision)
            record = RoundRecord(
                round=round_no,
                training_env=layout.name,
                frames=self.agent.counters.frames,
                train_frames=stats.frames if stats else 0,
                train_wall_s=t1 - t0,
                val_wall_s=t2 - t1,
                validated=validated,
                decision=decision.to_record(),
                episode_rewards=[float(r) for r in (stats.episode_rewards if stats else [])],
                train_success_rate=stats.train_success_rate if stats else 0.0,
            )
            self.history.append(record)
            self.state.save(
                self.controller, self.agent, self.history, self._wall(start), best=self._furthest_round() == round_no
            )
            self.publish.round(record, self.controller)
            log.info(
                "round %d in %s: %s -> %s (%s)",
                round_no,
                layout.name,
                ", ".join(f"{v['env']} {v['success_rate']:.3f}" for v in validated),
                decision.action,
                decision.reason,
            )
            if self.on_round is not None:
                self.on_round(record)
        return self._finish(start)

    def _train(self, layout: Layout, round_no: int, start: float) -> RoundStats | None:
        """One training round in ``layout``, cut short when a budget runs out; None when no frames are left."""
        frames = self.setup.agent.frames_per_round
        max_frames = self.setup.curriculum.max_frames
        if max_frames is not None:
            frames = max(min(frames, max_frames - self.agent.counters.frames), 0)
        if frames == 0:
            return None

        def out_of_budget() -> bool:
            return self.controller.out_of_budget(self.agent.counters.frames, self._wall(start)) is not None

        world = self.worlds.build(layout, seed=derive_layout_seed(self.seed, _WORLD_SEED + round_no))
        return train_round(
            self.agent,
            world,
            frames,
            seed=derive_layout_seed(self.seed, _COLLECTOR_SEED + round_no),
            on_batch=self.publish.train_metrics,
            metrics_every=self.setup.train_metrics_every,
            label=f"round {round_no} {layout.name}",
            should_stop=out_of_budget,
        )

    def _greedy(self) -> GreedyPolicy:
        """The policy validation and the final pass play (agent.turn_hysteresis reads the robot's turns)."""
        return self.agent.greedy()  # the agent holds the validated robot's turn directions

    def _validate_in_order(self) -> list[dict[str, Any]]:
        layouts = [self.suite_by_name[name] for name in self.controller.validation_order()]
        result = evaluate_suite(
            self.cfg,
            self._greedy(),
            layouts=layouts,
            stop_at_first_failure=self.controller.p_success,
            keep_trajectories=False,
        )
        return [
            {
                "env": r.name,
                "success_rate": r.success_rate,
                "episodes": r.episodes,
                "collision_rate": r.rate("collision"),
                "timeout_rate": r.rate("timeout"),
                "immobile_rate": r.rate("immobile"),
                "wall_s": r.wall_s,
            }
            for r in result.layouts
        ]

    def _carry_out(self, decision: Decision) -> Decision:
        """What a decision asks of the learner: a new layout from the failed V (Algorithm 2), and
        the exploration and replay options on a change of layout. Returns the decision as recorded."""
        if decision.action == "new_env":
            decision = self._make_layout(decision)
            if not self.setup.agent.keep_replay_across_layouts:
                self.agent.clear_replay()
        if decision.action in ("new_env", "advance") and self.setup.curriculum.restart_exploration:
            self.agent.restart_exploration()
        return decision

    def _new_agent(self, torch_seed: int) -> DQNAgent:
        """A DQN for the robot, its initial weights drawn after ``torch.manual_seed(torch_seed)``."""
        torch.manual_seed(torch_seed)
        setup = self.setup
        return DQNAgent.for_robot(
            setup.agent,
            setup.robot,
            setup.world.max_goal_distance,
            device=str(self.cfg.device),
            memory=memory_spec(setup.agent, setup.world),
        )

    def _fresh_agent(self, attempt: int) -> None:
        """A new network, target, optimizer, ε and replay for ``attempt``, seeded from the run seed
        and the attempt; the counters go on (run totals: budgets, metric steps, lr annealing)."""
        counters = self.agent.counters
        self.agent = self._new_agent(torch_seed=derive_layout_seed(self.seed, _ATTEMPT_SEED + attempt))
        self.agent.counters = counters
        log.info("attempt %d: a fresh network, an empty replay and ε = %g, back in T1", attempt, self.agent.epsilon)

    # -------------------------------------------------------------- layouts
    def _load(self, entry: TrainingLayout) -> Layout:
        if entry.origin == "generated":
            assert entry.path is not None, f"{entry.name}: a generated layout is loaded once saved (attach_layout)"
            return load_layout_file(entry.path)
        if entry.origin == "run_obstacles":
            return layout_from_config(self.cfg.obstacles, **arena_params(self.cfg))
        assert entry.source is not None, f"{entry.name}: a config layout names its source"
        return resolve_layout_ref(entry.source, **arena_params(self.cfg))

    def _make_layout(self, decision: Decision) -> Decision:
        """T_k+1 from the failed validation layout (Algorithm 2), saved with its picture; the
        decision with the layout attached."""
        from fbcl.layouts.mutate import mutate_layout
        from fbcl.layouts.render import render_layout_png

        # a new_env decision names the failed V and the new layout, and proposes a seed
        assert decision.failed_env is not None and decision.next_training_env is not None
        parent = self.suite_by_name[decision.failed_env]
        spec = self.setup.world
        seed = decision.layout.seed if decision.layout is not None else derive_layout_seed(self.seed, decision.round)
        assert seed is not None
        layout = mutate_layout(
            parent,
            int(seed),
            self.cfg.mutation,
            name=decision.next_training_env,
            size=spec.size,
            goal=parent.goal or spec.goal,
            goal_radius=spec.goal_radius,
            robot_radius=self.setup.robot.radius,
        )
        self.state.layouts_dir.mkdir(parents=True, exist_ok=True)
        path = layout.save(self.state.layouts_dir / f"{layout.name}.yaml")
        render_layout_png(layout, path.with_suffix(".png"), title=f"{layout.name} (from {parent.name}, seed {seed})")
        # the path the layout keeps after the state's atomic swap (RunState.save)
        return self.controller.attach_layout(str(path.resolve()), parent=parent.name, seed=int(seed))

    # -------------------------------------------------------------- budgets, resume
    def _wall(self, start: float) -> float:
        return self.wall_before + (time.perf_counter() - start)

    def _start_or_resume(self) -> None:
        if self.tracker.resumed:
            self.publish.skip_logged_train_steps()
        if not (self.tracker.resumed and self.state.exists()):
            if self.cfg.resume:
                log.info(
                    "resume=true: no unfinished run with config hash %s; starting afresh", self.tracker.config_hash
                )
            self.state.discard()
            self.publish.extra_layouts(self.setup.extra_layouts)
            return
        self.history, self.wall_before = self.state.load(self.controller, self.agent)
        published = self.publish.last_published_round()
        for record in self.history:  # rounds the interrupted launch saved but did not publish
            if record.round > published:
                self.publish.round(record, self.controller)
        log.info(
            "resumed run %s at round %d (%d frames, %.0f s so far)",
            self.tracker.run_id,
            self.controller.round,
            self.agent.counters.frames,
            self.wall_before,
        )

    # -------------------------------------------------------------- the end
    def _furthest_round(self) -> int | None:
        return furthest_round([(h.round, h.success_rates) for h in self.history], self.controller.p_success)

    def _final_round(self) -> int:
        """The round whose network the final pass scores (curriculum.final_network)."""
        last = self.controller.round
        if self.setup.curriculum.final_network == "last" or not self.state.best_path.is_file():
            return last
        furthest = self._furthest_round()
        return last if furthest is None else furthest

    def _final_pass(self, policy: GreedyPolicy, prefix: str, step: int) -> SuiteResult:
        result = evaluate_suite(self.cfg, policy, layouts=self.setup.suite, keep_trajectories=prefix == "final")
        self.publish.final_pass(result, prefix, step)
        return result

    def _finish(self, start: float) -> TrainResult:
        last_round = self.controller.round
        final_round = self._final_round()
        last = last_mean = None
        if final_round == last_round:
            final_path, policy = self.state.agent_path, self._greedy()
        else:
            # A budget ended the run after the network had drifted from its furthest-validated
            # round: score that round's network, and the last one beside it (last/...).
            final_path = self.state.best_path
            policy = load_greedy_policy(
                str(final_path),
                self.agent.obs_dim,
                self.agent.n_actions,
                device=str(self.cfg.device),
                # given, not read from the file: a resumed run's best checkpoint may predate them
                turn_direction=self.setup.robot.turn_direction,
            )
            last_result = self._final_pass(self._greedy(), "last", last_round)
            last = last_result.success_rates()
            last_mean = _mean(last)
            self.publish.copy(self.state.agent_path, "model", "last.pt")
        result = self._final_pass(policy, "final", last_round)
        final = result.success_rates()
        mean = _mean(final)
        test = test_mean = None
        if self.setup.test:
            # the held-out score: the same network on layouts, starts and noise validation never played
            test_result = evaluate_test_suite(self.setup.test, policy)
            self.publish.final_pass(test_result, "test", last_round)
            test = test_result.success_rates()
            test_mean = _mean(test)
            log.info(
                "test (%s): mean success %.3f over %d entries, lowest %s %.3f",
                test_result.suite,
                test_mean,
                len(test),
                min(test, key=test.__getitem__),
                min(test.values()),
            )
        self.tracker.log_metrics({"final/round": final_round}, step=last_round)
        self.publish.copy(final_path, "model", "final.pt")
        self.publish.figures(self.history, self.controller.validation_order(), result)
        model_uri = None
        if self.tracker.enabled and self.tracker.settings.log_model:
            try:  # an extra view of final.pt: its failure must not fail a run whose training is done
                model_uri = self.publish.model(policy.q_network, self._observation_example(policy), step=last_round)
            except Exception as exc:
                log.warning("the final network was not logged as an MLflow model (model/final.pt was): %s", exc)
        wall = self._wall(start)
        made = sum(1 for d in self.controller.decisions if d.action == "new_env")
        # the run's totals, so a report reads them as metrics (wall: training + validation, resumed parts summed)
        self.tracker.log_metrics(
            {
                "final/wall_s": wall,
                "final/frames": self.agent.counters.frames,
                "final/rounds": last_round,
                "final/layouts_made": made,
                "final/attempts": self.controller.attempt,
            },
            step=last_round,
        )
        log.info(
            "final: mean success %.3f over %d layouts with round %d's network after %d rounds, %d frames, %.0f s%s",
            mean,
            len(final),
            final_round,
            last_round,
            self.agent.counters.frames,
            wall,
            "" if last_mean is None else f" (the last network: mean {last_mean:.3f})",
        )
        train_result = TrainResult(
            run_id=self.tracker.run_id,
            rounds=last_round,
            frames=self.agent.counters.frames,
            wall_s=wall,
            final=final,
            mean_success_rate=mean,
            decisions=[d.to_record() for d in self.controller.decisions],
            training_layouts=[t.name for t in self.controller.training_layouts],
            checkpoint=str(final_path),
            state_dir=str(self.state.dir),
            final_round=final_round,
            last=last,
            last_mean_success_rate=last_mean,
            model_uri=model_uri,
            attempts=self.controller.attempt,
            test=test,
            test_mean_success_rate=test_mean,
        )
        self.publish.describe(
            self.controller.decisions[-1],
            final=final,
            mean=mean,
            rounds=last_round,
            final_round=final_round,
            last_mean=last_mean,
            training_layouts=train_result.training_layouts,
            frames=train_result.frames,
            wall_s=wall,
            attempts=self.controller.attempt,
            test=test,
        )
        return train_result

    def _observation_example(self, policy: GreedyPolicy, k: int = 8) -> np.ndarray:
        """Real observation stacks for the logged model's input example: ``policy`` playing from
        ``k`` starts spread over the first validation layout's perimeter, as validation plays
        them, taken a few steps in so each stack holds distinct states. Shape [<= k, obs_dim]."""
        from fbcl.agents.policy import policy_frames
        from fbcl.evaluation.runner import play
        from fbcl.layouts.suite import validation_starts
        from fbcl.world.arena import World
        from fbcl.world.robot import specs_from_config

        layout = self.setup.suite[0]
        radius, size = float(self.cfg.robot.diameter) / 2, tuple(float(v) for v in self.cfg.world.size)
        starts = validation_starts(self.cfg.validation, layout, radius, size=size)
        starts = starts[np.unique(np.linspace(0, len(starts) - 1, min(k, len(starts))).round().astype(int))]
        robot, spec = specs_from_config(self.cfg, layout)
        seen: list[np.ndarray] = []

        class Recording:  # the policy, keeping the network inputs it is shown (its memory's values too)
            name = policy.name
            frames = policy_frames(policy)
            stateful = policy.stateful

            def reset(self, num_robots: int) -> None:
                policy.reset(num_robots)

            def act(self, stacks: np.ndarray, robots: np.ndarray | None = None) -> np.ndarray:
                actions = policy.act(stacks, robots)
                seen.append(np.array(policy.last_input, dtype=np.float32))
                return actions

        world_spec = dataclasses.replace(spec, sync_robot_bodies=False)
        with World(robot, world_spec, layout, len(starts), seed=int(self.cfg.validation.seed)) as world:
            for _ in play(world, starts, Recording()):
                if len(seen) >= Recording.frames:
                    break
        return seen[-1]


def _cone(robot: RobotSpec) -> str:
    """A sensor cone in words: '1 ray' or '3 rays over 0.77 rad'."""
    if robot.sensor_rays == 1:
        return "1 ray"
    return f"{robot.sensor_rays} rays over {robot.sensor_aperture:g} rad"


def _mean(rates: dict[str, float]) -> float:
    return float(np.mean(list(rates.values())))
