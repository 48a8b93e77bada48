"""Generated instances are valid, varied and reproducible from their seed."""

from __future__ import annotations

import pytest

from tamp_mj import InstanceError, load_problem
from tamp_mj.generator import GeneratorSpec, generate_instance, instance_text, main
from tamp_mj.geometry import Rect


def test_the_same_seed_gives_the_same_instance():
    spec = GeneratorSpec(n_shelves=3, n_cans=5)
    assert instance_text(7, spec) == instance_text(7, spec)
    assert instance_text(7, spec) != instance_text(8, spec)


@pytest.mark.parametrize("seed", range(10))
def test_generated_cans_keep_apart_and_use_several_shelves(tmp_path, seed):
    problem = load_problem(generate_instance(seed, tmp_path / "g.rddl", GeneratorSpec(n_shelves=3, n_cans=6)))
    state = problem.initial
    assert len({c.shelf for c in state.cans.values()}) >= 2
    rects = {c: problem.can_rect(c, state) for c in problem.cans}
    for a in problem.cans:
        grown = Rect(rects[a].x0 - 0.49, rects[a].y0 - 0.49, rects[a].x1 + 0.49, rects[a].y1 + 0.49)
        for b in problem.cans:
            if a != b and state.cans[a].shelf == state.cans[b].shelf:
                assert not grown.overlaps(rects[b])


def test_a_request_too_crowded_for_the_shelves_is_an_instance_error(tmp_path):
    with pytest.raises(InstanceError, match="cannot place"):
        generate_instance(0, tmp_path / "g.rddl", GeneratorSpec(n_shelves=2, n_cans=80, shelf_size=5.0))


def test_a_single_shelf_is_refused_since_it_starts_at_the_goal(tmp_path):
    with pytest.raises(InstanceError, match="at least two shelves"):
        generate_instance(0, tmp_path / "g.rddl", GeneratorSpec(n_shelves=1, n_cans=3))


def test_the_generator_command_writes_a_loadable_instance(tmp_path, capsys):
    out = tmp_path / "cli.rddl"
    assert main(["--seed", "3", "--shelves", "4", "--cans", "2", "--can-size", "1.2", "1.3", "--out", str(out)]) == 0
    problem = load_problem(out)
    assert len(problem.shelves) == 4
    assert all(1.2 <= size <= 1.3 for sizes in problem.can_sizes.values() for size in sizes)


def test_the_generator_command_reports_an_impossible_request(tmp_path, capsys):
    assert main(["--shelves", "2", "--cans", "80", "--shelf-size", "4", "--out", str(tmp_path / "x.rddl")]) == 2
    assert "cannot place 80 cans" in capsys.readouterr().err
