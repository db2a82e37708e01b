"""The module gives the ironbag command's results on the same files."""

import json

import numpy as np
import pytest

import ironbag
from conftest import CONFIG, run_cli


def cli_classify(model_path, paths, *flags):
    out = run_cli("classify", "--json", "--model", model_path, *flags, *paths).stdout
    return {r["path"]: r for r in map(json.loads, out.splitlines())}


def assert_same(result, expected):
    """Every field of `classify --json`; the command prints doubles so that they parse back to
    the same bits, so the comparison is exact."""
    got = result.to_dict()
    for field in ("label", "nearest_class", "rejected", "cells", "descriptors", "d2", "threshold"):
        assert got[field] == expected[field], field
    assert got["weights"] == expected["weights"]
    assert result.label == (None if expected["label"] == "unknown" else expected["label"])


@pytest.mark.parametrize("reject", [True, False])
def test_classify_matches_the_command(data, model, scans, reject):
    expected = cli_classify(data["model"], scans, *([] if reject else ["--no-reject"]))
    assert len(expected) == len(scans)
    for path in scans:
        assert_same(model.classify(ironbag.read_cloud(path), reject=reject), expected[path])
    # The unknown shapes include rejected ones, so both paths of the label are compared.
    assert any(r["rejected"] for r in expected.values()) == reject


def test_classify_with_up_matches_the_command(data, model, scans):
    up = (0.3, -1.0, 0.2)  # a tilted camera's up: the upright shape features follow it
    expected = cli_classify(data["model"], scans, "--up", *map(str, up))
    for path in scans:
        assert_same(model.classify(ironbag.read_cloud(path), up=up), expected[path])
    with pytest.raises(ValueError, match="up"):
        model.classify(ironbag.read_cloud(scans[0]), up=(0, 0))
    with pytest.raises(ValueError, match="non-zero"):
        model.classify(ironbag.read_cloud(scans[0]), up=(0, 0, 0))


def test_classify_many_matches_the_command(data, model, scans):
    expected = cli_classify(data["model"], scans)
    results = model.classify_many([ironbag.read_cloud(p) for p in scans], threads=2)
    for path, result in zip(scans, results):
        assert_same(result, expected[path])


def test_train_folder_gives_the_commands_model(data, model):
    trained = ironbag.train_folder(data["shapes"], config=CONFIG, threads=2)
    assert trained.class_names == model.class_names == sorted(p.name for p in data["shapes"].iterdir())
    assert trained.config == model.config
    assert trained.threshold == model.threshold
    np.testing.assert_array_equal(trained.signatures, model.signatures)
    np.testing.assert_array_equal(trained.labels, model.labels)
    np.testing.assert_array_equal(trained.codebook, model.codebook)
    report = trained.train_report
    assert report["clouds"] == sum(report["clouds_per_class"].values()) + report["skipped_clouds"]
    assert model.train_report is None


def test_train_on_arrays_gives_the_same_model(data, model):
    dataset = ironbag.list_dataset(data["shapes"])
    clouds = [ironbag.read_cloud(path) for path, _, _ in dataset.scans]
    labels = [label for _, label, _ in dataset.scans]
    objects = [obj for _, _, obj in dataset.scans]
    trained = ironbag.train(clouds, labels, config=CONFIG, threads=1, objects=objects)
    assert trained.class_names == dataset.classes == model.class_names
    assert trained.config == model.config
    np.testing.assert_array_equal(trained.signatures, model.signatures)
    np.testing.assert_array_equal(trained.codebook, model.codebook)
    np.testing.assert_array_equal(trained.labels, model.labels)
    # With the objects, the rejection is calibrated on held-out objects as the command's is:
    # the same classifications, bit for bit.
    assert trained.threshold == model.threshold
    some = clouds[::7]
    assert [trained.classify(c).to_dict() for c in some] == [model.classify(c).to_dict() for c in some]
    # Without them every cloud is its own object: the same code book, another threshold.
    plain = ironbag.train(clouds, labels, config=CONFIG, threads=1)
    np.testing.assert_array_equal(plain.codebook, model.codebook)
    assert plain.threshold != model.threshold


def test_train_takes_each_clouds_up(data):
    dataset = ironbag.list_dataset(data["shapes"])
    assert dataset.ups == [None] * len(dataset)  # `dataset shapes` writes no manifest
    clouds = [ironbag.read_cloud(path) for path, _, _ in dataset.scans]
    labels = [label for _, label, _ in dataset.scans]
    level = ironbag.train(clouds, labels, config=CONFIG, threads=1)
    # The camera's -y given for every cloud is the default: the same model.
    given = ironbag.train(clouds, labels, config=CONFIG, threads=1, ups=np.tile([0.0, -1.0, 0.0], (len(clouds), 1)))
    some = clouds[::7]
    assert [given.classify(c).to_dict() for c in some] == [level.classify(c).to_dict() for c in some]
    # A tilted up moves the upright features, so the linear classifier's weights; classified
    # along the same up, a training cloud gets other weights than the level model gives it.
    tilt = (0.0, -0.8, 0.6)
    tilted = ironbag.train(clouds, labels, config=CONFIG, threads=1, ups=[tilt] * len(clouds))
    np.testing.assert_array_equal(tilted.signatures, level.signatures)
    assert [tilted.classify(c, up=tilt).weights for c in some] != [level.classify(c).weights for c in some]


def test_train_checks_objects_and_ups(data):
    dataset = ironbag.list_dataset(data["shapes"])
    clouds = [ironbag.read_cloud(path) for path, _, _ in dataset.scans[:4]]
    labels = ["a", "a", "b", "b"]
    with pytest.raises(ValueError, match=r"clouds and objects differ in number \(4 and 3\)"):
        ironbag.train(clouds, labels, objects=["o", "o", "p"])
    with pytest.raises(TypeError, match=r"objects\[1\] must be an object name"):
        ironbag.train(clouds, labels, objects=["o", 2, "p", "p"])
    with pytest.raises(ValueError, match=r"clouds and ups differ in number \(4 and 1\)"):
        ironbag.train(clouds, labels, ups=[(0, 0, 1)])
    with pytest.raises(ValueError, match=r"ups\[2\] must be a sequence of 3 numbers \(x, y, z\), got 2"):
        ironbag.train(clouds, labels, ups=[None, None, (0, 1), None])
    with pytest.raises(ValueError, match=r"ups\[0\] must be a finite non-zero vector"):
        ironbag.train(clouds, labels, ups=[(0, 0, 0), None, None, None])
    with pytest.raises(TypeError, match=r"ups\[3\] must be None or 3 numbers"):
        ironbag.train(clouds, labels, ups=[None, None, None, "up"])


def test_a_background_trains_as_the_commands_and_refuses_things_like_it(data, tmp_path):
    # The unknown shapes as background: train_folder gives the command's model (the same
    # classifications); train on arrays the same known-class part (its background clouds are
    # each their own object, so its linear fit weighs them otherwise).
    cli_model = tmp_path / "background.ibm"
    run_cli("train", "--data", data["shapes"], "--background", data["unknown"], "--out", cli_model,
            "--config", data["config"], "--quiet")
    loaded = ironbag.Model.load(cli_model)
    trained = ironbag.train_folder(data["shapes"], config=CONFIG, threads=2, background=data["unknown"])
    assert loaded.background and trained.background
    unknown = [ironbag.read_cloud(p) for p in sorted(data["unknown"].rglob("*.pcd"))]
    results = [trained.classify(c) for c in unknown]
    assert [r.to_dict() for r in results] == [loaded.classify(c).to_dict() for c in unknown]
    assert all(0.0 <= r.background <= 1.0 for r in results)
    assert all("background" in r.to_dict() for r in results)
    assert sum(r.label is None for r in results) >= len(results) * 3 // 4  # trained on them: refused
    report = trained.train_report
    assert report["background_clouds"] + report["skipped_background"] == len(unknown)
    # In memory: the known classes' part is the folder's model.
    dataset = ironbag.list_dataset(data["shapes"])
    clouds = [ironbag.read_cloud(path) for path, _, _ in dataset.scans]
    labels = [label for _, label, _ in dataset.scans]
    objects = [obj for _, _, obj in dataset.scans]
    arrays = ironbag.train(clouds, labels, config=CONFIG, threads=1, objects=objects, background=unknown)
    assert arrays.background
    np.testing.assert_array_equal(arrays.codebook, trained.codebook)
    assert arrays.threshold == trained.threshold
    plain = ironbag.Model.load(data["model"])
    assert not plain.background and plain.classify(unknown[0]).background == 0.0
    assert "background" not in plain.classify(unknown[0]).to_dict()
    with pytest.raises(ValueError, match="linear"):
        ironbag.train(clouds, labels, config={"classifier": {"method": "knn"}}, background=unknown)


def test_list_dataset_lists_what_the_command_wrote(data):
    dataset = ironbag.list_dataset(data["shapes"])
    files = sorted(str(p) for p in data["shapes"].rglob("*.pcd"))
    assert [path for path, _, _ in dataset.scans] == files
    assert len(dataset) == len(files)
    for path, label, obj in dataset.scans:
        assert obj.startswith(label + "/") and f"/{label}/" in path


def test_read_cloud_reads_every_format(tmp_path, cloud):
    # The command converts nothing, so the formats are written here: XYZ and ASCII PLY by hand.
    xyz = tmp_path / "c.xyz"
    xyz.write_text("".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in cloud.tolist()))
    np.testing.assert_array_equal(ironbag.read_cloud(xyz), cloud)
    ply = tmp_path / "c.ply"
    header = f"ply\nformat ascii 1.0\nelement vertex {len(cloud)}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    ply.write_text(header + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in cloud.tolist()))
    np.testing.assert_array_equal(ironbag.read_cloud(ply), cloud)


def write_depth_png(path, depth):
    """A 16-bit greyscale PNG (big-endian samples, no filter), written without any image library."""
    import struct
    import zlib

    height, width = depth.shape

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    rows = b"".join(b"\x00" + row.astype(">u2").tobytes() for row in depth)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 16, 0, 0, 0, 0))
    path.write_bytes(png + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


@pytest.mark.parametrize("sidecar", [None, {"fx": 300.0, "cy": 1.5}])
def test_read_cloud_back_projects_depth_pngs(tmp_path, sidecar):
    depth = np.array([[0, 1000, 1500, 2000], [2500, 0, 3000, 65535], [10, 20, 0, 40]], dtype=np.uint16)
    png = tmp_path / "d.png"
    write_depth_png(png, depth)
    k = {"fx": 525.0, "fy": 525.0, "cx": 319.5, "cy": 239.5, "depth_scale_m": 0.001}
    if sidecar:
        (tmp_path / "d.json").write_text(json.dumps(sidecar))
        k.update(sidecar)
    v, u = np.nonzero(depth)  # row-major order, zero pixels skipped
    z = depth[v, u] * k["depth_scale_m"]
    expected = np.stack([(u - k["cx"]) * z / k["fx"], (v - k["cy"]) * z / k["fy"], z], axis=1)
    np.testing.assert_allclose(ironbag.read_cloud(png), expected, rtol=1e-6, atol=1e-6)
    # Intrinsics given here apply when there is no sidecar.
    if not sidecar:
        mine = ironbag.read_cloud(png, intrinsics={"fx": 100.0, "fy": 100.0, "cx": 2.0, "cy": 1.0})
        np.testing.assert_allclose(mine[:, 0], (u - 2.0) * z / 100.0, rtol=1e-6, atol=1e-6)
