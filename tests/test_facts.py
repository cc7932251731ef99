"""The geometric-fact registry: every g_* condition of a schema is declared once, with as many
roles as the schema gives it, and the search's timed wrapper answers exactly the oracle's questions."""

from __future__ import annotations

import math

import pytest

from tamp.actions.facts import FACTS, GEOMETRIC
from tamp.actions.library import SCHEMAS
from tamp.actions.statics import StaticFacts
from tamp.geometry_oracle import ORACLE_QUESTIONS, GeometricOracle, MetricFactTable
from tamp.scenes import initial_state, load_scene


def test_every_geometric_condition_of_a_schema_is_a_declared_fact_with_its_roles():
    used = {}
    for s in SCHEMAS:
        for atom in s.static:
            if atom[0].startswith("g_"):
                used.setdefault(atom[0], set()).add(len(atom) - 1)
    assert set(used) == GEOMETRIC == set(FACTS)
    for name, arities in used.items():
        assert arities == {len(FACTS[name].roles)}, name


def test_a_fact_is_answered_by_its_declaration_and_cached():
    st = initial_state(load_scene("home", 1))
    sf = StaticFacts(st, MetricFactTable(st.catalogue))
    atom = ("g_press", "light_switch", "floor", "hand")
    assert sf.known(atom) is None
    assert sf.holds(atom) == FACTS["g_press"](sf, atom[1:])
    assert sf.known(atom) is not None
    with pytest.raises(ValueError, match="takes 3 arguments"):
        FACTS["g_press"](sf, ("light_switch", "floor"))


def test_the_timed_oracle_answers_exactly_the_protocols_questions():
    from planners.tamp_search import OutOfTime, TimedOracle

    cat = initial_state(load_scene("home", 1)).catalogue
    timed = TimedOracle(MetricFactTable(cat))
    assert isinstance(timed, GeometricOracle)
    assert set(ORACLE_QUESTIONS) == {"can_grasp", "can_place", "can_press", "fits", "can_hold", "door_to",
                                     "can_set_ramp"}
    assert timed.can_hold("milk") == MetricFactTable(cat).can_hold("milk") and timed.calls == 1
    with pytest.raises(AttributeError):
        timed.standing_height      # noqa: B018  (not a question of the protocol)
    late = TimedOracle(MetricFactTable(cat), deadline=-math.inf)
    with pytest.raises(OutOfTime):
        late.can_hold("milk")
