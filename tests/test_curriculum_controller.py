"""The curriculum controller (fbcl.curriculum): every branch of Algorithm 1 as fbcl implements it."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from fbcl.curriculum import (
    ACTIONS,
    CurriculumConfig,
    CurriculumController,
    Decision,
    derive_layout_seed,
    furthest_round,
    passes,
    play_in_order,
    validation_progress,
)

SUITE = ["v1", "v2", "v3", "v4"]
P = 0.99


def make(suite=SUITE, run_seed=7, obstacles=None, **cfg):
    return CurriculumController(CurriculumConfig(**cfg), suite, run_seed=run_seed, obstacles=obstacles)


def rates(*values):
    """validated pairs V1.. for the given rates."""
    return [(f"V{i + 1}", r) for i, r in enumerate(values)]


def run_script(ctrl, script, frames_per_round=100, wall_per_round=10.0):
    out = []
    for i, validated in enumerate(script):
        d = ctrl.decide(validated, frames=(i + 1) * frames_per_round, wall_s=(i + 1) * wall_per_round)
        if d.action == "new_env":
            d = ctrl.attach_layout(f"layouts/{d.next_training_env}.yaml")
        out.append(d)
    return out


# -- feedback: the paper's Fig. 2 / results sequence ---------------------------------------------

FIG2 = [
    # (validated, action, failed, training_env, next, id_train, id_val)
    (rates(0.923), "new_env", "V1", "T1", "T2", 1, 1),  # TE(1): fails V1
    (rates(0.998, 0.975), "new_env", "V2", "T2", "T3", 2, 2),  # TE(2): V1 ok, V2 new fail
    (rates(1.0, 0.993, 0.90), "new_env", "V3", "T3", "T4", 3, 3),  # TE(3): V3 new fail
    (rates(1.0, 0.95), "retrain", "V2", "T4", "T4", 4, 2),  # Fig. 2 row 4: passed before
    (rates(1.0, 1.0, 1.0, 0.995), "done", None, "T4", None, 4, 4),  # TE(4): all pass
]


def test_fig2_sequence():
    ctrl = make(n_train=4)
    for k, (validated, action, failed, train, nxt, id_train, id_val) in enumerate(FIG2, start=1):
        assert ctrl.current_training_env == train
        d = ctrl.decide(validated, frames=1000 * k, wall_s=60.0 * k)
        assert (d.round, d.action, d.failed_env, d.training_env, d.next_training_env, d.id_train, d.id_val) == (
            k,
            action,
            failed,
            train,
            nxt,
            id_train,
            id_val,
        ), d.reason
        if action == "new_env":
            assert d.layout.parent == failed
            assert d.layout.seed == derive_layout_seed(7, k)
            assert d.layout.path is None
            assert "never passed before" in d.reason
        else:
            assert d.layout is None
    assert ctrl.is_finished
    assert [t.name for t in ctrl.training_layouts] == ["T1", "T2", "T3", "T4"]
    assert [t.parent for t in ctrl.training_layouts] == [None, "V1", "V2", "V3"]
    assert ctrl.passed_before == ("V1", "V2", "V3", "V4")


def test_previously_passed_env_fails_later_retrains():
    ctrl = make()
    assert ctrl.decide(rates(1.0, 0.5), 10, 1.0).action == "new_env"  # V1 passed, V2 new fail
    d = ctrl.decide(rates(0.98), 20, 2.0)  # V1 passed before, now fails
    assert d.action == "retrain" and d.failed_env == "V1"
    assert d.next_training_env == d.training_env == "T2"
    assert "passed in an earlier round" in d.reason
    assert ctrl.id_train == 2


def test_passed_before_means_any_earlier_round_not_pseudocode_id_val():
    # Read literally, Algorithm 1 sets id_val <- 1 on round 2's retrain and, in round 3, calls V3
    # "not passed before" (id_val = 2 is not > 3): new_env. fbcl keeps every pass: V3 passed in round 1.
    ctrl = make()
    assert ctrl.decide(rates(1.0, 1.0, 1.0, 0.2), 10, 1.0).action == "new_env"  # V4 new -> T2
    assert ctrl.decide(rates(0.5), 20, 2.0).action == "retrain"  # V1 passed in round 1
    d = ctrl.decide(rates(1.0, 1.0, 0.7), 30, 3.0)
    assert d.action == "retrain" and d.failed_env == "V3" and d.next_training_env == "T2"
    assert ctrl.passed_before == ("V1", "V2", "V3")
    d = ctrl.decide(rates(1.0, 1.0, 1.0, 0.3), 40, 4.0)  # V4 never passed
    assert d.action == "new_env" and d.next_training_env == "T3"


def test_done_on_first_round():
    ctrl = make()
    d = ctrl.decide(rates(1, 1, 1, 1), 5, 0.5)
    assert d.action == "done" and d.failed_env is None and d.next_training_env is None
    assert d.ends_run and ctrl.is_finished
    with pytest.raises(RuntimeError, match="already finished"):
        ctrl.decide(rates(1, 1, 1, 1), 6, 0.6)


def test_generated_names_skip_taken_initial():
    ctrl = make(initial="t2")
    assert ctrl.current_training_env == "T2"
    assert ctrl.decide(rates(0.1), 1, 1.0).next_training_env == "T3"


# -- budgets -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "cfg, script, frames, wall, key",
    [
        (dict(max_rounds=2), [rates(0.5), rates(0.5)], [10, 20], [1, 2], "max_rounds=2"),
        (dict(max_frames=150), [rates(0.5), rates(1.0, 0.5)], [100, 150], [1, 2], "max_frames=150"),
        (dict(max_wall_s=30.0), [rates(0.5), rates(1.0, 0.5)], [10, 20], [29.9, 30.0], "max_wall_s=30"),
        (dict(n_train=2), [rates(0.5), rates(1.0, 0.5)], [10, 20], [1, 2], "n_train=2"),
        (dict(n_train=1), [rates(0.5)], [10], [1], "n_train=1"),
    ],
)
def test_budget_ends_run(cfg, script, frames, wall, key):
    ctrl = make(**cfg)
    decisions = [ctrl.decide(v, f, w) for v, f, w in zip(script, frames, wall)]
    assert [d.action for d in decisions[:-1]] == ["new_env"] * (len(script) - 1)
    last = decisions[-1]
    assert last.action == "budget" and key in last.reason, last.reason
    assert last.next_training_env is None and last.layout is None
    assert last.failed_env == script[-1][-1][0]  # the round was still validated and recorded
    assert [v[0] for v in last.validated] == [v[0] for v in script[-1]]
    assert ctrl.is_finished and last.ends_run
    assert len(ctrl.training_layouts) == min(len(script), cfg.get("n_train", 99))


def test_n_train_does_not_count_retrains():
    ctrl = make(n_train=2)
    assert ctrl.decide(rates(1.0, 0.5), 1, 1).action == "new_env"
    for k in range(5):
        assert ctrl.decide(rates(0.5), 2 + k, 2 + k).action == "retrain"
    d = ctrl.decide(rates(1.0, 1.0, 0.5), 10, 10)
    assert d.action == "budget" and "T3 would be training layout 3" in d.reason


def test_all_pass_beats_spent_budget():
    ctrl = make(max_rounds=1, max_frames=1, max_wall_s=1.0)
    assert ctrl.decide(rates(1, 1, 1, 1), 5, 5.0).action == "done"


def test_budget_reason_lists_every_spent_budget():
    ctrl = make(max_rounds=1, max_frames=10)
    d = ctrl.decide(rates(0.2), 10, 1.0)
    assert d.action == "budget"
    assert "max_rounds=1" in d.reason and "max_frames=10" in d.reason and "new_env" in d.reason


def test_out_of_budget_mid_round():
    ctrl = make(max_frames=100, max_wall_s=60)
    assert ctrl.out_of_budget(99, 59.0) is None
    assert "max_frames=100" in ctrl.out_of_budget(100, 0.0)
    assert "max_wall_s=60" in ctrl.out_of_budget(0, 60.0)
    assert make(max_wall_s=None).out_of_budget(10**12, 1e9) is None  # null = unlimited


# -- single and fixed ----------------------------------------------------------------------------


def test_single_retrains_until_max_rounds():
    ctrl = make(kind="single", max_rounds=3, obstacles="t4")
    acts = [ctrl.decide(v, i, i).action for i, v in enumerate([rates(0.5), rates(1, 0.2), rates(0.3)], 1)]
    assert acts == ["retrain", "retrain", "budget"]
    assert {d.training_env for d in ctrl.decisions} == {"T4"}
    assert ctrl.training_layouts[0].origin == "run_obstacles"
    assert ctrl.decisions[0].next_training_env == "T4"


def test_single_done_and_explicit_layout():
    ctrl = make(kind="single", layouts=["t3"], max_rounds=5, obstacles="t1")
    assert ctrl.current_training_env == "T3"
    assert ctrl.training_layouts[0].source == "t3"
    assert ctrl.decide(rates(0.5), 1, 1).action == "retrain"
    assert ctrl.decide(rates(1, 1, 1, 1), 2, 2).action == "done"


def test_single_needs_obstacles_when_layouts_empty():
    with pytest.raises(ValueError, match="run's obstacles"):
        make(kind="single")


FIXED = ["t1", "t2", "t3"]


def test_fixed_feedback_mode():
    ctrl = make(kind="fixed", layouts=FIXED)
    script = [
        (rates(0.5), "advance", "T1", "T2"),  # V1 never passed: next listed
        (rates(1.0, 0.5), "advance", "T2", "T3"),  # V2 never passed: next listed
        (rates(0.5), "retrain", "T3", "T3"),  # V1 passed before: retrain
        (rates(1.0, 1.0, 0.5), "retrain", "T3", "T3"),  # new failure but no layout left
        (rates(1, 1, 1, 1), "done", "T3", None),
    ]
    for k, (v, action, train, nxt) in enumerate(script, 1):
        d = ctrl.decide(v, k, k)
        assert (d.action, d.training_env, d.next_training_env, d.layout) == (action, train, nxt, None), d.reason
        assert d.changes_training_env == (action == "advance")
    assert [t.source for t in ctrl.training_layouts] == FIXED


def test_fixed_schedule_mode():
    ctrl = make(kind="fixed", layouts=FIXED, rounds_per_layout=2)
    acts = [(d.action, d.training_env) for d in (ctrl.decide(rates(0.5), k, k) for k in range(1, 7))]
    assert acts == [
        ("retrain", "T1"),
        ("advance", "T1"),
        ("retrain", "T2"),
        ("advance", "T2"),
        ("retrain", "T3"),
        ("retrain", "T3"),
    ]


def test_fixed_advance_past_n_train_is_budget():
    ctrl = make(kind="fixed", layouts=FIXED, n_train=2)
    assert ctrl.decide(rates(0.5), 1, 1).action == "advance"
    d = ctrl.decide(rates(1.0, 0.5), 2, 2)
    assert d.action == "budget" and "n_train=2" in d.reason


def test_fixed_accepts_layout_files():
    ctrl = make(kind="fixed", layouts=["runs/a/T2.yaml", "t3"])
    assert ctrl.current_training_env == "T2"
    assert ctrl.current_training_layout.source == "runs/a/T2.yaml"


# -- the decision record -------------------------------------------------------------------------

RECORD_TYPES = {
    "round": int,
    "id_train": int,
    "id_val": int,
    "training_env": str,
    "validated": list,
    "p_success": float,
    "action": str,
    "failed_env": (str, type(None)),
    "next_training_env": (str, type(None)),
    "layout": (dict, type(None)),
    "reason": str,
    "attempt": int,
}


def test_record_schema_every_action():
    decisions = []
    for cfg, script in [
        ({}, [rates(0.5), rates(1.0, 0.5), rates(0.5), rates(1, 1, 1, 1)]),
        (dict(kind="fixed", layouts=FIXED), [rates(0.5)]),
        (dict(max_rounds=1), [rates(0.5)]),
        (dict(restart_after=1), [rates(0.5)]),
    ]:
        decisions += run_script(make(**cfg), script)
    assert {d.action for d in decisions} == set(ACTIONS)
    for d in decisions:
        rec = d.to_record()
        assert list(rec) == list(RECORD_TYPES)  # exactly these keys, in this order
        for key, typ in RECORD_TYPES.items():
            assert isinstance(rec[key], typ), (key, rec[key])
        assert rec["action"] in ACTIONS and rec["round"] >= 1
        for item in rec["validated"]:
            assert list(item) == ["env", "success_rate"]
            assert isinstance(item["env"], str) and isinstance(item["success_rate"], float)
        assert rec["id_val"] == len(rec["validated"])
        if rec["action"] == "new_env":
            assert list(rec["layout"]) == ["parent", "seed", "path"]
            assert isinstance(rec["layout"]["seed"], int) and isinstance(rec["layout"]["path"], str)
        else:
            assert rec["layout"] is None
        assert json.loads(json.dumps(rec)) == rec
        assert Decision.from_record(rec) == d


def test_record_example():
    ctrl = make(run_seed=3)
    d = ctrl.decide([("v1", 0.5)], 100, 12.5).with_layout("curriculum/layouts/T2.yaml")
    assert d.to_record() == {
        "round": 1,
        "id_train": 1,
        "id_val": 1,
        "training_env": "T1",
        "validated": [{"env": "V1", "success_rate": 0.5}],
        "p_success": 0.99,
        "action": "new_env",
        "failed_env": "V1",
        "next_training_env": "T2",
        "layout": {"parent": "V1", "seed": derive_layout_seed(3, 1), "path": "curriculum/layouts/T2.yaml"},
        "reason": d.reason,
        "attempt": 1,
    }


def test_attach_layout_and_with_layout():
    ctrl = make()
    d = ctrl.decide(rates(0.5), 1, 1)
    d2 = ctrl.attach_layout("a/T2.yaml", seed=5)
    assert d2.layout.to_dict() == {"parent": "V1", "seed": 5, "path": "a/T2.yaml"}
    assert ctrl.last_decision == d2 and d.layout.path is None
    assert ctrl.current_training_layout.path == "a/T2.yaml"
    assert ctrl.state_dict()["decisions"][-1]["layout"]["path"] == "a/T2.yaml"
    ctrl.decide(rates(0.5), 2, 2)  # V1 never passed: another new_env
    r = ctrl.decide(rates(1.0, 0.5), 3, 3)
    assert r.action == "new_env"
    ctrl2 = make()
    ctrl2.decide(rates(1, 0.5), 1, 1)
    ctrl2.decide(rates(0.5), 2, 2)  # retrain
    with pytest.raises(ValueError, match="not new_env"):
        ctrl2.attach_layout("x.yaml")
    with pytest.raises(ValueError, match="only a new_env"):
        ctrl2.last_decision.with_layout("x.yaml")


# -- validated input -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "validated, message",
    [
        ([], "no validation results"),
        ([("V2", 0.5)], "suite order"),
        ([("V1", 0.5), ("V2", 1.0)], "stop at the first failure"),
        ([("V1", 1.0), ("V2", 1.0)], "play must go on to V3"),
        ([("V1", 1.5)], r"in \[0, 1\]"),
        ([("V1", float("nan"))], r"in \[0, 1\]"),
    ],
)
def test_bad_validated(validated, message):
    with pytest.raises(ValueError, match=message):
        make().decide(validated, 1, 1.0)


def test_accepts_dict_items_and_any_case():
    d = make().decide([{"env": "v1", "success_rate": 1}, {"env": "V2", "success_rate": 0.0}], 1, 1.0)
    assert d.validated == (("V1", 1.0), ("V2", 0.0))


def test_counters_must_not_go_back():
    ctrl = make()
    ctrl.decide(rates(1, 0.5), 100, 10.0)
    with pytest.raises(ValueError, match="frames"):
        ctrl.decide(rates(0.5), 99, 11.0)
    with pytest.raises(ValueError, match="wall_s"):
        ctrl.decide(rates(0.5), 100, 9.0)
    assert ctrl.round == 1  # a refused call changes nothing


# -- play_in_order -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "values, expected_len",
    [
        ([1.0, 1.0, 1.0], 3),
        ([0.5, 1.0, 1.0], 1),
        ([1.0, 0.98, 1.0], 2),
        ([1.0, 1.0, 0.0], 3),
    ],
)
def test_play_in_order(values, expected_len):
    calls = []

    def evaluate(name):
        calls.append(name)
        return values[int(name[1:]) - 1]

    played = play_in_order(["V1", "V2", "V3"], evaluate, P)
    assert calls == ["V1", "V2", "V3"][:expected_len]
    assert played == [(n, values[i]) for i, n in enumerate(calls)]


def test_threshold_is_inclusive():
    assert passes(396 / 400, 0.99) and not passes(395 / 400, 0.99)
    assert passes(1.0, 1.0) and passes(0.3, 0.1 * 3)
    ctrl = make()
    assert ctrl.play(lambda n: 396 / 400)[-1] == ("V4", 0.99)


def test_play_rejects_bad_rate():
    with pytest.raises(ValueError, match="V1"):
        play_in_order(["V1"], lambda n: -0.1, P)


# -- layout seeds --------------------------------------------------------------------------------


def test_derive_layout_seed_pinned_and_spread():
    assert derive_layout_seed(0, 1) == 885223441  # pinned: changing it changes every run's layouts
    seeds = {derive_layout_seed(s, r) for s in range(5) for r in range(1, 21)}
    assert len(seeds) == 100 and all(0 <= s < 2**31 for s in seeds)
    assert derive_layout_seed(-3, 2) == derive_layout_seed(-3, 2)


def test_derive_layout_seed_stable_across_processes():
    code = "from fbcl.curriculum import derive_layout_seed as d; print(d(42, 3))"
    outs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": h},
        ).stdout.strip()
        for h in ("1", "2")
    }
    assert outs == {str(derive_layout_seed(42, 3))}


@pytest.mark.parametrize("args", [(1.5, 1), (0, 0), (True, 1), (0, "1")])
def test_derive_layout_seed_bad_input(args):
    with pytest.raises(ValueError):
        derive_layout_seed(*args)


# -- resume --------------------------------------------------------------------------------------

RESUME_SCRIPT = [
    rates(0.5),
    rates(1.0, 0.4),
    rates(0.9),
    rates(1.0, 1.0, 0.2),
    rates(1.0, 0.9),
    rates(1.0, 1.0, 1.0, 0.3),
    rates(1, 1, 1, 1),
]


@pytest.mark.parametrize(
    "cfg",
    [
        {},
        dict(kind="fixed", layouts=FIXED, rounds_per_layout=2),
        dict(kind="single", layouts=["t2"]),
        dict(restart_after=2),
    ],
)
def test_state_dict_resume_is_identical(cfg):
    whole = [d.to_record() for d in run_script(make(**cfg), RESUME_SCRIPT)]
    for cut in range(len(RESUME_SCRIPT)):
        first = make(**cfg)
        run_script(first, RESUME_SCRIPT[:cut])
        state = json.loads(json.dumps(first.state_dict()))  # through JSON, as a saved file would
        second = make(**cfg)
        second.load_state_dict(state)
        assert second.state_dict() == first.state_dict()
        rest = []
        for i, v in enumerate(RESUME_SCRIPT[cut:], start=cut):
            d = second.decide(v, frames=(i + 1) * 100, wall_s=(i + 1) * 10.0)
            if d.action == "new_env":
                d = second.attach_layout(f"layouts/{d.next_training_env}.yaml")
            rest.append(d.to_record())
        assert [d.to_record() for d in second.decisions] == whole
        assert rest == whole[cut:]


def test_load_state_dict_refuses_other_config():
    state = make().state_dict()
    with pytest.raises(ValueError, match="validation_order"):
        make(suite=["v1", "v2"]).load_state_dict(state)
    with pytest.raises(ValueError, match="run_seed"):
        make(run_seed=8).load_state_dict(state)
    with pytest.raises(ValueError, match="kind"):
        make(kind="single", layouts=["t1"]).load_state_dict(state)
    with pytest.raises(ValueError, match="version"):
        make().load_state_dict({**state, "version": 99})


# -- purity --------------------------------------------------------------------------------------


@pytest.mark.parametrize("module", ["fbcl.curriculum", "fbcl.curriculum.records"])
def test_import_is_pure(module):
    code = (
        f"import sys, {module}; "
        "print(sorted(m for m in ('torch', 'pybullet', 'mlflow', 'torchrl') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# ----------------------------------------------------------------- the furthest-validated round
@pytest.mark.parametrize(
    "validated, expected",
    [
        ([("V1", 0.5)], (0, 0.5)),
        ([("V1", 0.99), ("V2", 0.7)], (1, 0.7)),
        ([("V1", 1.0), ("V2", 0.99), ("V3", 0.989)], (2, 0.989)),
        ([("V1", 1.0), ("V2", 0.995)], (2, 1.0)),  # all passed (a done round)
        ([], (0, 1.0)),
    ],
)
def test_validation_progress_counts_passes_in_order_then_the_first_failure(validated, expected):
    assert validation_progress(validated, 0.99) == expected


@pytest.mark.parametrize(
    "rounds, expected",
    [
        ([], None),
        ([(1, [("V1", 0.3)]), (2, [("V1", 0.8)]), (3, [("V1", 0.6)])], 2),
        # passing more layouts beats a higher rate on an earlier one
        ([(1, [("V1", 0.99), ("V2", 0.1)]), (2, [("V1", 0.98)])], 1),
        ([(1, [("V1", 0.99), ("V2", 0.5)]), (2, [("V1", 0.99), ("V2", 0.6)])], 2),
        # ties go to the later round
        ([(4, [("V1", 0.5)]), (5, [("V1", 0.5)])], 5),
    ],
)
def test_furthest_round(rounds, expected):
    assert furthest_round(rounds, 0.99) == expected


# -- restarts (curriculum.restart_after) ---------------------------------------------------------


def test_restart_after_starts_over_in_t1_and_numbers_new_layouts_on():
    ctrl = make(restart_after=2, n_train=2)
    script = [rates(0.5), rates(1.0, 0.5), rates(0.5), rates(1.0, 0.5), rates(1.0, 1.0, 0.5), rates(1, 1, 1, 1)]
    decisions = run_script(ctrl, script)
    assert [(d.action, d.training_env, d.next_training_env, d.attempt) for d in decisions] == [
        ("new_env", "T1", "T2", 1),
        ("restart", "T2", "T1", 1),  # 2 rounds of attempt 1 without passing everything
        ("new_env", "T1", "T3", 2),  # V1 "never passed" by the fresh network: a new layout, not a retrain
        ("restart", "T3", "T1", 2),
        # attempt 3's second layout is the run's fourth but the attempt's second: n_train=2 allows it
        ("new_env", "T1", "T4", 3),
        ("done", "T4", None, 3),  # done at the attempt's second round: done beats a restart
    ]
    assert [d.id_train for d in decisions] == [1, 2, 1, 3, 1, 4]
    assert "restart_after=2" in decisions[1].reason and "attempt 2" in decisions[1].reason
    assert [t.name for t in ctrl.training_layouts] == ["T1", "T2", "T3", "T4"]
    assert ctrl.attempt == 3 and ctrl.is_finished


def test_restart_clears_what_the_attempt_passed():
    ctrl = make(restart_after=2)
    ctrl.decide(rates(1.0, 0.5), 1, 1)
    ctrl.attach_layout("layouts/T2.yaml")
    assert ctrl.decide(rates(0.5), 2, 2).action == "restart"  # V1 passed before: a retrain, but the attempt is over
    assert ctrl.passed_before == () and ctrl.current_training_env == "T1"


def test_n_train_counts_the_layouts_of_one_attempt():
    ctrl = make(restart_after=3, n_train=2)
    ctrl.decide(rates(0.5), 1, 1)
    ctrl.attach_layout("layouts/T2.yaml")
    d = ctrl.decide(rates(1.0, 0.5), 2, 2)
    assert d.action == "budget" and "n_train=2" in d.reason  # T3 would be the attempt's third


def test_budget_beats_a_restart():
    ctrl = make(restart_after=1, max_wall_s=5.0)
    d = ctrl.decide(rates(0.5), 1, 6.0)
    assert d.action == "budget" and "otherwise restart" in d.reason


def test_state_saved_before_restarts_loads_as_one_attempt():
    ctrl = make()
    run_script(ctrl, [rates(0.5), rates(1.0, 0.5)])
    state = ctrl.state_dict()
    for key in ("current", "attempt", "attempt_start_round", "attempt_layouts"):
        del state[key]
    for record in state["decisions"]:
        del record["attempt"]
    again = make(restart_after=3)
    again.load_state_dict(state)
    assert again.attempt == 1 and again.current_training_env == "T3" and again.id_train == 3
    assert again.decide(rates(1.0, 0.5), 300, 30.0).action == "restart"  # round 3 of attempt 1
