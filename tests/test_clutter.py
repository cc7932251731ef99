"""Cluttered scenes (tamp.clutter): more objects without changing the problem, valid by the loader's rules,
the same for the same seed."""

from __future__ import annotations

import math

import pytest

from tamp.clutter import FLOOR_GAP, cluttered, goal_names
from tamp.errors import TampError
from tamp.footprint import Footprint
from tamp.scenes import load_scene


@pytest.mark.parametrize("domain", ["home", "factory"])
def test_a_cluttered_scene_has_more_objects_and_leaves_the_goals_alone(domain):
    base = load_scene(domain, 1)
    c2, c4 = cluttered(domain, 1, 2), cluttered(domain, 1, 4)
    assert c2.movable == c4.movable == sum(not base.catalogue[n].fixed for n in base.objects)
    assert 1.4 < c2.achieved < c4.achieved <= 4.0          # what fitted: fewer than asked when the room is full
    named = goal_names(domain)
    sc = c4.scene
    for name, template in c4.added.items():
        assert name in sc.poses and name not in base.catalogue.objects
        assert template not in named and sc.catalogue[name].shape == base.catalogue[template].shape
        assert sc.supports[name][1] not in named           # nothing on or in what a goal names
    # everything of the shipped scene stands where it stood
    assert all(sc.poses[n] == p for n, p in base.poses.items())


def test_floor_extras_keep_the_routes_open_and_the_same_seed_gives_the_same_scene():
    c = cluttered("home", 1, 4)
    sc = c.scene
    floor = [n for n in c.added if sc.supports[n][1] == "floor"]
    assert floor
    others = [n for n in sc.objects if n not in c.added and sc.supports.get(n, ("", ""))[1] == "floor"
              and sc.catalogue[n].shape not in ("patch",)]
    for n in floor:
        p, o = sc.poses[n], sc.catalogue[n]
        grown = Footprint(p.x, p.y, o.size[0] + 2 * FLOOR_GAP - 0.01, o.size[1] + 2 * FLOOR_GAP - 0.01, p.yaw)
        for m in others:
            q, mo = sc.poses[m], sc.catalogue[m]
            assert not grown.overlaps(Footprint(q.x, q.y, mo.size[0], mo.size[1], q.yaw)), (n, m)
        sx, sy, _ = sc.robot_start
        assert math.hypot(p.x - sx, p.y - sy) > 1.0
    again = cluttered("home", 1, 4, seed=0)
    assert again.raw == c.raw
    assert cluttered("home", 1, 4, seed=1).raw != c.raw
    assert cluttered("home", 1, 1).added == {} and cluttered("home", 1, 1).scene is load_scene("home", 1)


def test_a_bad_factor_is_named():
    with pytest.raises(TampError, match="a clutter factor is a whole number >= 1"):
        cluttered("home", 1, 0)


@pytest.mark.drake
def test_a_cluttered_scene_passes_drakes_shape_check_and_the_light_still_gets_switched_off():
    pytest.importorskip("pydrake")
    from drake_scenes.scene_check import shape_conflicts
    from planners.tamp_search import plan_tamp
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state

    c = cluttered("home", 1, 2, conflicts=shape_conflicts)
    assert c.added and shape_conflicts(c.scene) == []
    r = plan_tamp(c.scene, goal_from_key("home", "light_off", initial_state(c.scene)), seed=0, time_limit=90)
    assert r.solved, r.reason
