"""learning.guide: ToolNet and the tool table's oracle as tool scorers of the guided planner."""

from __future__ import annotations

import pytest

from learning import guide
from planners.guidance import NO_TOOL, ToolQuery, ToolScorer, guide_candidates, tool_schedule
from tamp.errors import TampError
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene


def query(domain: str, number: int, key: str) -> ToolQuery:
    sc = load_scene(domain, number)
    st = initial_state(sc)
    g = goal_from_key(domain, key, st)
    return ToolQuery(sc, st, g, guide_candidates(sc, st, g))


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory):
    """A ToolNet (+NT) trained for 3 epochs on the tiny data set (tests/learning/conftest.py)."""
    import json

    from typer.testing import CliRunner

    from learning.dataset.records import SCHEMA, write_manifest
    from tamp.cli.main import app
    from tests.learning.conftest import TABLE, tiny_records

    root = tmp_path_factory.mktemp("guide")
    folder = root / "plans" / "home"
    write_manifest(folder, "home", complete=False)
    plans, cells = tiny_records()
    with open(folder / "journal.jsonl", "w") as f:
        for r in plans + cells:
            f.write(json.dumps(r) + "\n")
        for scene, goal in TABLE:
            f.write(json.dumps({"schema": SCHEMA, "kind": "pair", "id": f"home/{scene}/{goal}"}) + "\n")
    out = root / "home.pt"
    r = CliRunner().invoke(app, ["train", "-d", "home", "--data", str(root / "plans"), "-v", "nt", "--epochs", "3",
                                 "-o", str(out)])
    assert r.exit_code == 0, r.output
    return root / "plans", out


def test_toolnet_scores_the_candidates_and_no_tool(tiny_checkpoint):
    _, ck = tiny_checkpoint
    s = guide.ToolNetScorer(ck, "home")
    assert isinstance(s, ToolScorer) and s.name == "toolnet" and s.describe().startswith("toolnet (nt ")
    q = query("home", 1, "milk_in_fridge")
    p = s.score(q)
    assert NO_TOOL in p and set(q.candidates) <= set(p) | {NO_TOOL}
    assert all(0.0 <= v <= 1.0 for v in p.values())
    assert s.last is not None and s.last.scene == "home/1"
    att = tool_schedule(p, q.candidates)
    assert att[-1].full
    with pytest.raises(TampError, match="a home model; the scene is factory/1"):
        s.score(query("factory", 1, "generator_on"))


def test_the_oracle_puts_the_tool_tables_fastest_first(tiny_checkpoint):
    data, _ = tiny_checkpoint
    o = guide.OracleScorer.from_data(data, "home")
    assert isinstance(o, ToolScorer) and o.name == "oracle"
    q = query("home", 1, "milk_in_fridge")
    p = o.score(q)
    assert p["stool"] == 1.0 and p["chair"] == 0.4 and p["mop"] == 0.0 and p[NO_TOOL] == 0.0
    assert tool_schedule(p, q.candidates)[0].allowed == ("stool",)
    p2 = o.score(query("home", 2, "clean_dirt"))          # mop 22 s fastest; no tool 40 s is not acceptable
    assert p2["mop"] == 1.0 and p2[NO_TOOL] == 0.1
    with pytest.raises(TampError, match="no tool-table entry for home/4 goal 'milk_in_fridge'"):
        o.score(query("home", 4, "milk_in_fridge"))


def test_make_scorer_names_every_mistake(tiny_checkpoint, tmp_path):
    data, ck = tiny_checkpoint
    assert guide.make_scorer("none", "home") is None
    assert guide.make_scorer("random", "home", seed=4).seed == 4
    assert guide.make_scorer("relaxed", "home").name == "relaxed"
    assert guide.make_scorer("toolnet", "home", checkpoint=ck).name == "toolnet"
    assert guide.make_scorer("oracle", "home", data=data).name == "oracle"
    with pytest.raises(TampError, match="unknown --guide 'toolnett' \\(did you mean: toolnet.*; valid: none, toolnet, "):
        guide.make_scorer("toolnett", "home")
    with pytest.raises(TampError, match="--guide toolnet: checkpoint .*missing.pt not found"):
        guide.make_scorer("toolnet", "home", checkpoint=tmp_path / "missing.pt")
    with pytest.raises(TampError, match="a home model, not factory"):
        guide.make_scorer("toolnet", "factory", checkpoint=ck)
    assert guide.default_guide("home") in ("toolnet", "none")


@pytest.mark.slow
@pytest.mark.drake
def test_plan_guided_by_a_checkpoint_says_so_and_records_it_in_the_plan_file(tiny_checkpoint, tmp_path):
    pytest.importorskip("pydrake")
    import json

    from typer.testing import CliRunner

    from tamp.cli.main import app

    _, ck = tiny_checkpoint
    out = tmp_path / "plan.json"
    r = CliRunner().invoke(app, ["plan", "-d", "home", "-s", "1", "-g", "light_off", "-c", str(ck), "--json", str(out)])
    assert r.exit_code == 0, r.output
    assert f"guide: toolnet (nt {ck}); likelihoods " in r.stdout.replace("\n", "")
    assert "guide toolnet: attempt " in r.stdout and "found the plan" in r.stdout
    s = json.loads(out.read_text())["stats"]
    assert s["guide"] == "toolnet" and s["guide_attempt"] >= 1 and s["guide_likelihoods"]
    assert {t for t, _ in s["guide_likelihoods"]} >= {"no_tool", "stool"}
    again = CliRunner().invoke(app, ["replay", str(out)])
    assert again.exit_code == 0, again.output


def test_warm_loads_the_word_model_before_any_new_name(tiny_checkpoint, monkeypatch):
    """The benchmark warms the guide before its clock: the word model a new object's name needs is then
    loaded, so scoring on the clock only encodes."""
    from learning import embeddings as em

    _, ck = tiny_checkpoint
    s = guide.ToolNetScorer(ck, "home")
    s.warm()                                   # the tiny checkpoint embeds with GloVe
    assert em._glove.cache_info().currsize == 1
    loads = []
    monkeypatch.setattr(em, "_minilm", lambda: loads.append(1))
    em.Embedder("minilm").warm()
    assert loads == [1]
