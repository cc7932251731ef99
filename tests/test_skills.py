"""The skill registry: every action schema of both domains is refined by exactly one skill, its
argument roles name real parameters, and a refinement failure is a typed Blocked."""

from __future__ import annotations

import pytest

from planners.blocked import FACT_KINDS, Blocked, Kind, StepFailure
from planners.refine.skills import REGISTRY, SKILLS, family, skill_for
from planners.refine.skills.base import Roles, Skill
from tamp.actions.library import SCHEMAS
from tamp.plan import Step


def test_every_schema_of_both_domains_has_exactly_one_skill():
    # both domains ground the one schema library (tamp.actions.library.SCHEMAS)
    claimed = [name for s in SKILLS for name in s.schemas]
    assert len(claimed) == len(set(claimed)), "a schema claimed by two skills"
    assert set(REGISTRY) == {s.name for s in SCHEMAS}


def test_roles_bind_a_step_by_parameter_name_not_position():
    # the tool of an operate is its ?t wherever the schema puts it
    assert skill_for("clean").args(Step("clean", ("dirt", "mop", "table", "floor"), 0.0)).tool == "mop"
    assert skill_for("weld").args(Step("weld", ("part", "station", "floor", "welder"), 0.0)).tool == "welder"
    a = skill_for("pull_with").args(Step("pull_with", ("book", "shelf", "floor", "stick", "floor"), 0.0))
    assert (a.target, a.support, a.tool) == ("book", "shelf", "stick")
    assert skill_for("switch_off").args(Step("switch_off", ("light_switch", "floor"), 0.0)).tool is None


def test_a_skill_refuses_a_role_its_schema_does_not_have():
    with pytest.raises(ValueError, match="no parameter"):
        Skill("bad", "pick", {"pick_up": Roles("o", tool="t")})
    with pytest.raises(ValueError, match="no schema"):
        Skill("bad", "pick", {"pick_upp": Roles("o")})


def test_families_the_search_reads():
    assert family("move_to") == family("move_to_ramp_top") == family("move_to_lift_gate") == "move"
    assert family("pick_up") == "pick" and family("drop") == "place" and family("open") == "door"
    assert family("fly_to") == family("push_up_ramp") == "unsupported"


def test_an_ik_failure_blocks_the_fact_its_skill_declares():
    b = skill_for("place_in_bin").blocked(Step("place_in_bin", ("bottle", "dumpster", "floor"), 0.0), "floor")
    assert b == Blocked(Kind.CANNOT_PLACE, obj="bottle", relation="in", support="dumpster", level="floor")
    assert b.kind in FACT_KINDS
    b = skill_for("switch_on_with").blocked(Step("switch_on_with", ("light_switch", "floor", "stick"), 0.0), "floor")
    assert (b.kind, b.tool) == (Kind.CANNOT_PRESS, "stick")
    assert skill_for("switch_on").blocked(Step("switch_on", ("light_switch", "floor"), 0.0), "floor").tool == "hand"


def test_a_step_failure_carries_a_blocked_and_nothing_else():
    with pytest.raises(TypeError):
        StepFailure("no path", ("no_path", "fridge"))
    f = StepFailure("no path", Blocked(Kind.NO_PATH, obj="fridge"))
    sealed = f.blocked.sealed_by(("fridge",))
    assert f.kind is Kind.NO_PATH and not f.blocked.sealed
    assert sealed.sealed and sealed.doors == ("fridge",) and sealed.obj == "fridge"


def test_the_geometric_facts_a_skill_rests_on_come_from_its_schemas():
    assert skill_for("pick_up_cleared").facts() >= {"g_grasp_clear"}
    assert "g_stick" in skill_for("stick").facts()
    assert skill_for("move_to").facts() == frozenset()
