"""learning.models and learning.train: the variants' outputs, masking, and a tiny model that overfits."""

from __future__ import annotations

import pytest
import torch

from learning import _torch  # noqa: F401  (PyG shim)
from learning.data import load_dataset
from learning.embeddings import Embedder
from learning.examples import Encoder, build_examples
from learning.models import VARIANTS, ModelConfig, RelationalConv, ToolNet, bce_loss, top_choices, variant
from torch_geometric.data import Batch


@pytest.fixture(scope="module")
def glove_examples(tmp_path_factory):
    from tests.learning.conftest import tiny_records
    from learning.fixtures import write_dataset

    folder = tmp_path_factory.mktemp("d")
    write_dataset(folder, "home", *tiny_records())
    ds = load_dataset(folder, "home")
    enc = Encoder("home", Embedder("glove"))
    return enc, build_examples(ds, enc, weighted=True)


def test_variants_are_cumulative():
    flags = [variant(v) for v in VARIANTS]
    assert [f.metric for f in flags] == [False] + [True] * 6
    assert [f.local for f in flags] == [False] * 3 + [True] * 4
    assert [f.embedding for f in flags] == ["glove"] * 5 + ["minilm"] * 2
    assert [f.weighted for f in flags] == [False] * 6 + [True]
    with pytest.raises(ValueError, match="valid: ggcn, metric"):
        variant("gcn")


def test_relational_conv_is_rgcn_mean():
    from torch_geometric.nn import RGCNConv

    torch.manual_seed(0)
    x = torch.randn(7, 5)
    ei = torch.tensor([[0, 1, 2, 3, 4, 5, 6, 0], [1, 2, 3, 4, 5, 6, 0, 3]])
    et = torch.tensor([0, 1, 2, 0, 1, 2, 0, 1])
    ours = RelationalConv(5, 3)
    ref = RGCNConv(5, 5, 3, aggr="mean", root_weight=False, bias=False)
    with torch.no_grad():
        ref.weight.copy_(ours.weight)
    assert torch.allclose(ours(x, ei, et), ref(x, ei, et), atol=1e-5)


@pytest.mark.parametrize("name", ["ggcn", "metric", "attn", "l", "nt"])
def test_outputs_are_masked_to_the_tools_present(glove_examples, name):
    enc, ex = glove_examples
    names, texts = enc.vectors()
    torch.manual_seed(0)
    m = ToolNet(ModelConfig(name, enc.embedder.dim, len(enc.tools), hidden=16), names, texts).eval()
    cases = [c for c in ex.cases if c.scene == 3] + [c for c in ex.cases if c.scene == 1][:1]
    b = Batch.from_data_list([c.data for c in cases])
    s = m(b)
    ptr = b.ptr.tolist()
    for g, c in enumerate(cases):
        got = [c.names[int(n) - ptr[g]] for n, gb in zip(s.cand_index, s.cand_batch) if int(gb) == g]
        assert got == [t for t in enc.tools if t in c.names]            # home/3: no stool
    p = torch.exp(s.logp)
    assert ((p > 0) & (p < 1)).all() and s.nt_logp.shape == (len(cases),)
    if variant(name).no_tool:   # (1 - p_nt) p_t + p_nt: no tool and the tools' scale share one probability
        assert torch.allclose(torch.exp(s.nt_logp) + torch.exp(s.nt_log1mp), torch.ones(len(cases)))
    assert len(top_choices(s, len(cases))) == len(cases)


def test_a_tool_outside_the_fixed_list_is_no_candidate_of_a_fixed_head(glove_examples):
    enc, ex = glove_examples
    names, texts = enc.vectors()
    d = ex.cases[0].data.clone()
    stool = ex.cases[0].names.index("stool")
    d.tool_id[stool] = -1                   # as a new object of a scene file would be
    for name, expect in (("ggcn", False), ("l", True)):
        m = ToolNet(ModelConfig(name, enc.embedder.dim, len(enc.tools), hidden=16), names, texts).eval()
        s = m(Batch.from_data_list([d]))
        assert (stool in s.cand_index.tolist()) is expect


@pytest.mark.parametrize("name", ["ggcn", "l"])
def test_a_tiny_model_lowers_its_loss_and_overfits(glove_examples, name):
    from learning.train import TrainConfig, accuracy_of, fit, model_config

    enc, ex = glove_examples
    names, texts = enc.vectors()
    train = [d for *_, d in ex.train]
    tc = TrainConfig(epochs=80, batch_size=4, lr=1e-2, hidden=32, patience=100, dropout=0.0, seed=0)
    res = fit(train, [], model_config(name, enc.embedder.dim, len(enc.tools), tc), tc, names, texts)
    losses = [h["loss"] for h in res.history]
    assert losses[-1] < 0.5 * losses[0]
    # +W targets: the fastest tool outweighs the slower ones, so every training state gets it
    assert accuracy_of(res.model, [c for c in ex.cases if not c.removed]) == 1.0


def test_same_seed_same_weights(glove_examples):
    from learning.train import TrainConfig, fit, model_config

    enc, ex = glove_examples
    names, texts = enc.vectors()
    train = [d for *_, d in ex.train]
    tc = TrainConfig(epochs=3, batch_size=4, hidden=16, seed=7)
    a, b = (fit(train, [], model_config("nt", enc.embedder.dim, len(enc.tools), tc), tc, names, texts)
            for _ in range(2))
    for k, v in a.model.state_dict().items():
        assert torch.equal(v, b.model.state_dict()[k]), k


def test_loss_weights_graphs(glove_examples):
    enc, ex = glove_examples
    names, texts = enc.vectors()
    m = ToolNet(ModelConfig("l", enc.embedder.dim, len(enc.tools), hidden=16), names, texts).eval()
    d1, d2 = ex.train[0][2].clone(), ex.train[1][2].clone()

    def loss(*ds):
        b = Batch.from_data_list(list(ds))
        with torch.no_grad():
            return float(bce_loss(m(b), b))

    l1, l2 = loss(d1), loss(d2)
    d1.weight, d2.weight = torch.tensor([3.0]), torch.tensor([1.0])
    assert loss(d1, d2) == pytest.approx((3 * l1 + l2) / 4, rel=1e-5)


def test_a_copys_name_shares_its_templates_minilm_vector_without_loading_minilm(monkeypatch):
    import numpy as np

    import learning.embeddings as em

    table = em.EmbeddingTable("minilm", em.DIMS["minilm"])
    table.names["glue"] = np.arange(em.DIMS["minilm"], dtype=np.float32)
    emb = Embedder("minilm", table)

    def no_model(phrases):
        raise AssertionError(f"MiniLM loaded for {phrases}")

    monkeypatch.setattr(em, "_minilm_encode", no_model)
    v = emb.names(["glue_2", "glue"])
    assert (v[0] == v[1]).all() and emb.source("name:glue_2") == "minilm, as glue"
    with pytest.raises(AssertionError, match="MiniLM loaded for"):
        emb.names(["welding torch"])          # a name of words not embedded yet does need the model


def test_minilm_vectors_are_kept_on_disk_and_a_torn_cache_is_only_lost_time(monkeypatch, tmp_path):
    """A new name's MiniLM vector is encoded once per machine: a later process reads it from the phrase
    cache without loading the model; a corrupt cache file is read as empty and rewritten."""
    import numpy as np

    from learning import embeddings as em
    from learning import phrase_cache

    monkeypatch.setenv("TOOLNET_CACHE", str(tmp_path))
    calls = []

    class Fake:
        def encode(self, phrases, show_progress_bar=False):
            calls.append(list(phrases))
            return np.stack([np.full(em.DIMS["minilm"], len(p), np.float32) for p in phrases])

    monkeypatch.setattr(em, "_minilm", lambda: Fake())
    v1 = em.Embedder("minilm").names(["zebra_lamp", "glue"])
    assert calls == [["zebra lamp"], ["glue"]]                    # each phrase encoded on its own
    v2 = em.Embedder("minilm").names(["glue", "zebra_lamp"])      # a new table, as in a new process
    assert calls == [["zebra lamp"], ["glue"]] and (v2[0] == v1[1]).all() and (v2[1] == v1[0]).all()
    path = phrase_cache.cache_file(em._minilm_id(), em.DIMS["minilm"])
    assert path.is_relative_to(tmp_path) and set(phrase_cache.read(path, em.DIMS["minilm"])) == {"zebra lamp", "glue"}
    path.write_text('{"format": "toolnet-phrase-vectors", "vectors": {"glue": [1, 2')     # torn
    assert phrase_cache.read(path, em.DIMS["minilm"]) == {}
    em.Embedder("minilm").names(["glue"])
    assert calls[-1] == ["glue"] and set(phrase_cache.read(path, em.DIMS["minilm"])) == {"glue"}


def test_a_minilm_vector_does_not_depend_on_the_phrases_encoded_with_it(monkeypatch, tmp_path):
    """Training on MiniLM vectors is reproducible only if a phrase's vector is the same bits whatever
    else was encoded in the same call: batched with a longer phrase (padded), MiniLM's output moves
    by ~1e-7, and a model trained on it takes another path."""
    from learning import embeddings as em

    monkeypatch.setenv("TOOLNET_CACHE", str(tmp_path / "a"))
    alone = em.Embedder("minilm").names(["tape"])[0]
    monkeypatch.setenv("TOOLNET_CACHE", str(tmp_path / "b"))      # an empty cache: encoded again
    batched = em.Embedder("minilm").names(["a long handled welding torch with a spare nozzle", "tape", "glue"])[1]
    assert batched.tobytes() == alone.tobytes()
