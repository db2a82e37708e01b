"""Train, save, load, classify: the loaded model is the trained one."""

import numpy as np
import pytest

import ironbag
from conftest import CONFIG


@pytest.fixture(scope="module")
def trained(data):
    dataset = ironbag.list_dataset(data["shapes"])
    clouds = [ironbag.read_cloud(p) for p, _, _ in dataset.scans]
    labels = [label for _, label, _ in dataset.scans]
    config = {**CONFIG, "knn": {"neighbours": 9}, "seed": 7}
    return ironbag.train(clouds, labels, config=config, threads=2), clouds, labels


def test_train_save_load_classify(tmp_path, trained, scans):
    model, clouds, labels = trained
    path = tmp_path / "model.ibm"
    model.save(path)
    model.save(str(path))  # over the existing file, from a str
    loaded = ironbag.Model.load(str(path))
    for attribute in ("class_names", "config", "num_signatures", "words", "descriptor_dim", "whitened_dim",
                      "threshold"):
        assert getattr(loaded, attribute) == getattr(model, attribute), attribute
    for array in ("signatures", "labels", "codebook"):
        np.testing.assert_array_equal(getattr(loaded, array), getattr(model, array))
    assert loaded.train_report is None and model.train_report["clouds"] == len(clouds)
    assert repr(loaded) == repr(model)
    for path_ in scans:
        cloud = ironbag.read_cloud(path_)
        for reject in (True, False):
            assert loaded.classify(cloud, reject=reject).to_dict() == model.classify(cloud, reject=reject).to_dict()


def test_the_model_keeps_what_it_was_trained_with(trained):
    model, clouds, labels = trained
    assert model.class_names == sorted(set(labels))
    assert model.config["knn"]["neighbours"] == 9 and model.config["seed"] == 7
    assert model.config["codebook"]["words"] == model.words == 20
    defaults = ironbag.default_config()
    assert set(model.config) == set(defaults) and defaults["knn"]["neighbours"] == 17
    assert model.num_signatures == len(clouds) - model.train_report["skipped_clouds"]
    assert sorted(model.train_report["clouds_per_class"]) == model.class_names
    # The training clouds are mostly recognised (rejection off: the labels of the kNN).
    results = model.classify_many(clouds, reject=False)
    right = sum(r.label == label for r, label in zip(results, labels))
    assert right >= 0.8 * len(clouds)
    for r in results:
        assert r.label == r.nearest_class and r.label_index == model.class_names.index(r.label)
        assert set(r.weights) == set(model.class_names)
        assert max(r.weights, key=r.weights.get) == r.label
        assert r.threshold == model.threshold and not r.rejected


def test_rejection_labels_unknown_as_none(model, data):
    unknown = [ironbag.read_cloud(p) for p in sorted(data["unknown"].rglob("*.pcd"))]
    results = model.classify_many(unknown)
    rejected = [r for r in results if r.rejected]
    assert rejected, "some unknown shapes are rejected"
    for r in rejected:
        assert r.label is None and r.label_index == -1 and r.score > r.threshold
        assert r.nearest_class in model.class_names and r.to_dict()["label"] == "unknown"
        assert "unknown" in repr(r)
