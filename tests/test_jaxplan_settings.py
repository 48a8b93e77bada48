"""The JaxPlan configs, the planning variant of the domain and the skeleton: no compiling needed."""

from __future__ import annotations

import re

import numpy as np
import pytest

from tamp_mj.errors import PlanningError
from tamp_mj.planners.jaxplan.cache import cache_dir
from tamp_mj.planners.jaxplan.instance import limited_instance
from tamp_mj.planners.jaxplan.settings import load_settings
from tamp_mj.planners.jaxplan.skeleton import skeleton_from_plan
from tamp_mj.planners.reference import reference_plan
from tamp_mj.problem import load_problem
from tamp_mj.rddl_files import RDDL_DIR, instance_path


def test_the_paper_config_is_the_papers_best_with_straight_through_and_pgpe_off():
    settings = load_settings("jaxplan_paper")
    assert (settings.weight, settings.learning_rate, settings.epochs) == (1.0, 0.1, 10000)
    assert (settings.horizon, settings.batch_size) == (200, 128)
    assert not settings.straight_through and not settings.pgpe and not settings.surrogate
    assert settings.policy == "JaxStraightLinePlan"
    assert settings.train_seconds >= 1e6, "the paper ran all its epochs; JaxPlan 3.1 stops after 120 s by default"


def test_options_override_a_config_and_keep_their_types():
    settings = load_settings("jaxplan_paper").with_options({"weight": "0.05", "epochs": "7", "pgpe": "true", "other": 1})
    assert settings.weight == 0.05 and settings.epochs == 7 and settings.pgpe is True


def test_an_unknown_config_names_the_ones_that_exist():
    with pytest.raises(PlanningError, match="jaxplan_paper"):
        load_settings("no_such_config")


def test_the_compilation_cache_follows_its_environment_variable(monkeypatch, tmp_path):
    monkeypatch.setenv("TAMP_MJ_JAX_CACHE", str(tmp_path / "cache"))
    assert cache_dir() == tmp_path / "cache"


@pytest.mark.parametrize("name", ["domain.rddl", "domain_stochastic.rddl"])
def test_the_planning_variant_is_the_domain_word_for_word_except_its_reward(name):
    def body(text: str) -> str:
        text = re.sub(r"//.*", "", text)
        text = re.sub(r"PROGRESS_WEIGHT\s*:[^;]*;", "", text)
        text = re.sub(r"reward\s*=.*?;\s*termination", "termination", text, flags=re.S)
        return " ".join(text.split())

    original = (RDDL_DIR / name).read_text()
    variant = (RDDL_DIR / f"planning_{name}").read_text()
    assert body(variant) == body(original)
    assert "PROGRESS_WEIGHT * (extend-conditions" in variant


def test_a_skeleton_keeps_the_plans_boolean_actions_and_frees_a_move_before_each_grasp(instance0):
    plan = reference_plan(instance0)
    skeleton = skeleton_from_plan(instance0, plan, horizon=30)
    booleans = sum(int(v.sum()) for v in skeleton.booleans.values())
    assert booleans == sum(any(isinstance(x, bool) for x in a.values()) for a in plan)
    assert skeleton.booleans["pick-up"].shape == (30, len(instance0.cans))
    for step in np.flatnonzero(skeleton.booleans["pick-up"].sum(axis=1) + skeleton.booleans["put-down"].sum(axis=1)):
        assert skeleton.free[step - 1] == 1.0
    assert skeleton.free[skeleton.length:].sum() == 0


def test_a_skeleton_longer_than_the_horizon_is_refused(instance0):
    with pytest.raises(PlanningError, match="horizon"):
        skeleton_from_plan(instance0, reference_plan(instance0), horizon=3)


def test_the_one_boolean_config_is_the_paper_config_with_max_nondef_actions_1():
    paper, variant = load_settings("jaxplan_paper"), load_settings("jaxplan_paper_nondef1")
    assert (paper.max_nondef_actions, variant.max_nondef_actions) == (0, 1)
    assert variant == paper.with_options({"max_nondef": 1})
    assert variant.compile_key() != paper.compile_key()


def test_a_limited_instance_is_a_copy_with_max_nondef_actions_k_and_the_original_is_untouched(monkeypatch, tmp_path):
    monkeypatch.setenv("TAMP_MJ_JAX_CACHE", str(tmp_path / "jax"))
    original = instance_path(2)
    before = original.read_text()
    copy = limited_instance(original, 1)
    assert copy.parent == tmp_path / "instances" and original.read_text() == before
    assert load_problem(copy).model.max_allowed_actions == 1
    assert load_problem(2).model.max_allowed_actions > 1
    assert limited_instance(original, 1) == copy
    with pytest.raises(PlanningError, match="at least 1"):
        limited_instance(original, 0)


PAPER_CONFIG = (RDDL_DIR.parent / "configs" / "jaxplan_paper.cfg").read_text()


@pytest.mark.parametrize("content, reason", [
    (b"just some text\n", "not a JaxPlan .cfg file: line 1 comes before any [section] header"),
    (bytes(range(256)), "is not a text file (not UTF-8)"),
    (PAPER_CONFIG.replace("[Optimize]", "[Optimise]").encode(), "missing section [Optimize]"),
    (PAPER_CONFIG.replace("epochs=10000", "").encode(), "[Optimize] epochs: missing setting"),
    (PAPER_CONFIG.replace("epochs=10000", "epochs=many").encode(), "[Optimize] epochs: not a Python literal: 'many'"),
    (PAPER_CONFIG.replace("epochs=10000", "epochs=1.5").encode(), "[Optimize] epochs: must be an int, got 1.5"),
    (PAPER_CONFIG.replace("sigmoid_weight=1.0", "sigmoid_weight=-1").encode(), "[Compiler] sigmoid_weight: must be greater than 0"),
    (PAPER_CONFIG.replace("[Planner]", "[Planner]\n[Planner]").encode(), "section 'Planner' already exists"),
])
def test_a_bad_config_file_is_refused_before_the_run_in_one_line_naming_the_file_and_setting(tmp_path, capsys, content, reason):
    from tamp_mj import run

    config = tmp_path / "bad.cfg"
    config.write_bytes(content)
    with pytest.raises(PlanningError, match=re.escape(reason)):
        load_settings(config)
    assert run.main(["--plan", "jaxplan-paper", f"config={config}", "render=false", f"out={tmp_path / 'out'}"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: config: {config}: ") and reason in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_every_checked_in_config_passes_the_checks():
    for config in (RDDL_DIR.parent / "configs").glob("*.cfg"):
        assert load_settings(config).epochs >= 1
