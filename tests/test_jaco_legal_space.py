"""The Jaco over the legal instance space: each instance drawn (edges, corners, touching cans, other shelf, arm and
can sizes, 2 to 6 shelves, and the paper's four) is realised to the goal with every step consistent, or refused
by the Jaco's limits before any physics runs (tamp_mj.arms.limits): the instance when it is loaded, or the first
step of its plan that the Jaco cannot do (tamp_mj.realisable)."""

from __future__ import annotations

import pytest

from tamp_mj import InstanceError, load_problem
from tamp_mj.errors import PreconditionError
from tamp_mj.generator import SPACE, generate_instance
from tamp_mj.planners.reference import reference_plan
from tamp_mj.realisable import check_plan

from realisation import assert_mirrored

SEEDS_PER_REGION = 4

CASES = [("paper", instance) for instance in range(4)] + [(region, seed) for region in SPACE for seed in range(SEEDS_PER_REGION)]
"""52 instances: the paper's four and four seeds of each of the generator's twelve regions."""

REFUSED = {
    ("3 x 3, arm 0.5", 0): "instance",  # a side of 0.51 units: too thin for the fingers at 5 cm per unit
    ("3 x 3, arm 0.5", 1): "instance",
    ("wide cans", 0): "instance",
    ("touching", 0): "plan",  # a grasp beside a touching can, 0.3 mm short (the mirror realises it on the meshes)
    ("5 x 20", 1): "plan",  # a put-down within the fingers' reach of a can, at 3.36 cm per unit (the mirror refuses it too)
}
"""The instances the Jaco's limits refuse, and where. The reference planner places cans without knowing the
Jaco's fingers, so a change to it may move a put-down into or out of their reach: then this table changes."""


@pytest.mark.parametrize("region, seed", CASES, ids=[f"{region} {seed}" for region, seed in CASES])
def test_an_instance_drawn_from_the_legal_space_is_realised_by_the_jaco_or_refused_by_its_limits(region, seed, tmp_path):
    instance = seed if region == "paper" else generate_instance(seed, tmp_path / "drawn.rddl", SPACE[region])
    try:
        problem = load_problem(instance, arm="jaco")
    except InstanceError as refused:
        assert REFUSED.get((region, seed)) == "instance", f"refused, and not in REFUSED: {refused}"
        assert refused.field.startswith(("SIZE_X_c(", "SIZE_Y_c(")) and "for the Jaco's hand" in refused.reason
        return
    plan = reference_plan(problem)
    try:
        check_plan(problem, plan, "jaco")
    except PreconditionError as refused:
        assert REFUSED.get((region, seed)) == "plan", f"refused, and not in REFUSED: {refused}"
        assert "the Jaco's fingers around" in refused.reason
        return
    assert (region, seed) not in REFUSED, "realised, and in REFUSED"
    assert_mirrored(problem, plan)
