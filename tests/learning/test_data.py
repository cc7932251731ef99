"""learning.data and learning.examples: a journal-only data set, labels, +W weights, splits."""

from __future__ import annotations

import json

import pytest

from learning.data import (NO_TOOL, fastest_ids, labels_by_pair, load_dataset, make_split, records_digest,
                           restrict)
from learning.dataset.records import DataError


def test_a_journal_only_folder_loads(tiny_data):
    ds = load_dataset(tiny_data, "home")            # data/plans -> data/plans/home
    assert ds.source.endswith("plans/home") and not ds.complete and ds.pairs == 6
    assert len(ds.plans) == 11 and len(ds.cells) == 10
    assert load_dataset(tiny_data / "home", "home").digest == ds.digest


def test_digest_ignores_record_order(tiny_data):
    ds = load_dataset(tiny_data, "home")
    assert records_digest(ds.plans[::-1], ds.cells[::-1]) == ds.digest
    assert records_digest(ds.plans[1:], ds.cells) != ds.digest


def test_wrong_domain_and_missing_folder_are_one_line_errors(tiny_data, tmp_path):
    with pytest.raises(DataError, match="holds 'home' data, not 'factory'"):
        load_dataset(tiny_data / "home", "factory")
    with pytest.raises(DataError, match="no data set here"):
        load_dataset(tmp_path / "nowhere", "home")


def test_labels_from_the_table(tiny_data):
    lab = labels_by_pair(load_dataset(tiny_data, "home"))
    m1 = lab[(1, "milk_in_fridge")]
    assert m1.fastest == {"stool"} and m1.acceptable == {"stool", "chair"}   # 48 <= 1.25 x 40
    m2 = lab[(2, "milk_in_fridge")]
    assert m2.fastest == {"stool"} and m2.acceptable == {"stool"} and m2.lenient == {"stool", "chair"}
    assert lab[(2, "clean_dirt")].lenient == {"mop", NO_TOOL}
    assert restrict(m1, ["chair"]).acceptable == {"chair"}


def test_fastest_plans_get_the_full_weight(tiny_data):
    from learning.embeddings import Embedder
    from learning.examples import Encoder, build_examples

    ds = load_dataset(tiny_data, "home")
    fast = fastest_ids(ds)
    assert "home/1/milk_in_fridge/stool/s0" in fast and "home/1/milk_in_fridge/chair/s0" not in fast
    enc = Encoder("home", Embedder("glove"))
    ex = build_examples(ds, enc, weighted=True)
    by = {(s, g, d.num_nodes): d for s, g, d in ex.train}
    d = next(d for (s, g, _), d in by.items() if (s, g) == (1, "milk_in_fridge") and d.num_nodes == 41)
    names = [enc.vocab.names[i] for i in d.name_id.tolist()]
    y = dict(zip(names, d.y.tolist()))
    assert float(d.weight) == 1.5 and y["stool"] == pytest.approx(1 / 1.5) and y["chair"] == pytest.approx(0.5 / 1.5)
    unweighted = build_examples(ds, enc, weighted=False)
    assert sorted(float(d.weight) for *_, d in unweighted.train)[-1] == 2.0
    # cases: one per state; the removal copy is labelled by its own plan
    assert len(ex.cases) == 7 and sum(bool(c.removed) for c in ex.cases) == 1


def test_split_by_scene_is_seeded(tiny_data):
    s = make_split(3, ["a", "b", "c", "d"], seed=0)
    assert s == make_split(3, ["d", "c", "b", "a"], seed=0)
    assert len(s.val_goals) == 2 and set(s.val_goals) | set(s.test_goals) == {"a", "b", "c", "d"}
    assert s.part(1, "a") == "train" and {s.part(3, g) for g in "abcd"} == {"val", "test"}


def test_a_corrupt_packed_file_names_its_line(tiny_data):
    import gzip

    folder = tiny_data / "home"
    with gzip.open(folder / "plans.jsonl.gz", "wt") as f:
        f.write(json.dumps({"schema": 1, "kind": "plan", "id": "x"}) + "\n{not json\n")
    with pytest.raises(DataError, match="line 2"):
        load_dataset(tiny_data, "home")
