"""Node embeddings: word-vector files, the cached sentence-model table, frozen vs trainable."""
from __future__ import annotations

import gzip

import numpy as np
import pytest
import torch

from grasp.model import embeddings as E
from grasp.model.errors import EmbeddingError, TogError


def _write(path, rows, header=None, gz=False):
    text = (f"{header}\n" if header else "") + "".join(f"{w} {' '.join(map(str, v))}\n" for w, v in rows)
    if gz:
        with gzip.open(path, "wt") as f:
            f.write(text)
    else:
        path.write_text(text)
    return path


def test_word_vectors_whole_phrase_words_and_missing(tmp_path):
    f = _write(tmp_path / "glove.txt", [("mug", [1, 0, 0]), ("pick", [0, 2, 0]), ("up", [0, 0, 4]),
                                        ("pick_up", [9, 9, 9]), ("hand", [2, 2, 2])])
    out = E.load_word_vectors(f, ["mug", "pick up", "hand over", "xyzzy"])
    assert out.shape == (4, 3)
    assert out[0].tolist() == [1, 0, 0]
    assert out[1].tolist() == [9, 9, 9]  # whole phrase preferred
    assert out[2].tolist() == [2, 2, 2]  # words found are averaged, unknown ones skipped
    assert out[3].tolist() == [0, 0, 0]
    avg = E.load_word_vectors(_write(tmp_path / "g2.txt", [("pick", [0, 2, 0]), ("up", [0, 0, 4])]), ["pick up"])
    assert avg[0].tolist() == [0, 1, 2]
    mean = E.load_word_vectors(f, ["mug", "hand", "xyzzy"], missing="mean")
    assert mean[2].tolist() == pytest.approx([1.5, 1.0, 1.0])
    with pytest.raises(EmbeddingError, match="xyzzy"):
        E.load_word_vectors(f, ["mug", "xyzzy"], missing="error")


def test_word_vectors_numberbatch_header_prefix_and_gzip(tmp_path):
    rows = [("/c/en/mug", [1, 1]), ("/c/de/becher", [5, 5]), ("/c/en/pick_up", [3, 4])]
    f = _write(tmp_path / "nb.txt.gz", rows, header="3 2", gz=True)
    out = E.load_word_vectors(f, ["Mug", "pick_up"])
    assert out.tolist() == [[1, 1], [3, 4]]


def test_word_vectors_errors(tmp_path):
    with pytest.raises(EmbeddingError):
        E.load_word_vectors(tmp_path / "nope.txt", ["mug"])
    bad = _write(tmp_path / "bad.txt", [("mug", [1, 2]), ("cup", [1, 2, 3])])
    with pytest.raises(EmbeddingError, match="expected 2"):
        E.load_word_vectors(bad, ["mug", "cup"])
    with pytest.raises(EmbeddingError):
        E.load_word_vectors(_write(tmp_path / "x.txt", [("cat", [1])]), ["mug"])
    assert issubclass(EmbeddingError, TogError)


def test_labels_key_depends_on_labels_and_order():
    assert E.labels_key(["mug", "cup"]) != E.labels_key(["cup", "mug"])
    assert E.labels_key(["pick_up"]) == E.labels_key(["pick up"])  # what is embedded is the same


def test_text_embeddings_real_model_and_cache(tmp_path, monkeypatch, adj):
    table = E.text_embeddings(adj, cache_dir=tmp_path)
    assert table.shape == (adj.num_nodes, 384) and table.dtype == torch.float32
    files = list(tmp_path.glob("*.npy"))
    assert len(files) == 1
    names = list(adj.names)
    cos = lambda a, b: float(table[names.index(a)] @ table[names.index(b)])
    assert cos("mug.n.04", "cup.n.01") > cos("mug.n.04", "knife.n.01")  # semantics survive
    monkeypatch.setattr(E, "embed_texts", lambda texts: (_ for _ in ()).throw(AssertionError("cache missed")))
    again = E.text_embeddings(adj, cache_dir=tmp_path)  # served from disk
    assert torch.equal(again, table)
    monkeypatch.setattr(E, "embed_texts", lambda texts: np.ones((len(texts), 384), np.float32))
    other = E.text_embeddings(list(adj.labels) + ["spatula"], cache_dir=tmp_path)  # another graph
    assert other.shape == (adj.num_nodes + 1, 384) and len(list(tmp_path.glob("*.npy"))) == 2


def test_node_table_frozen_or_trainable():
    t = torch.randn(5, 3)
    frozen = E.NodeTable(t)
    assert list(frozen.parameters()) == [] and "table" in frozen.state_dict()
    train = E.NodeTable(t, trainable=True)
    assert [p.shape for p in train.parameters()] == [(5, 3)]
    assert torch.equal(train(torch.tensor([1, 1]))[0], t[1])
    with pytest.raises(EmbeddingError):
        E.NodeTable(torch.randn(5))


def test_glosses_tell_homonym_classes_apart(tmp_path):
    import kg
    from kg.adjacency import adjacency

    adj = adjacency(kg.open().data(), "tasks+wordnet")
    i, j = adj.index("fork.n.01"), adj.index("fork.n.04")
    bare = E.text_embeddings(adj, cache_dir=tmp_path, glosses=False)
    assert torch.equal(bare[i], bare[j])  # both are "fork"
    table = E.text_embeddings(adj, cache_dir=tmp_path)  # "<label>: <gloss>"
    cos = lambda a, b: float(table[adj.index(a)] @ table[adj.index(b)])
    assert cos("fork.n.01", "fork.n.04") < 0.9
    assert cos("fork.n.01", "spoon.n.01") > cos("fork.n.04", "spoon.n.01")  # cutlery beside cutlery
    k = adj.index("pour")
    assert torch.allclose(table[k], bare[k])  # a task has no gloss: its label
    assert len(list(tmp_path.glob("*.npy"))) == 2
