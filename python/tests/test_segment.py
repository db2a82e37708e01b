"""ironbag.segment and ironbag.ScenePipeline: whole frames split into objects, as `ironbag scene`."""

import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import ironbag
from conftest import run_cli

SHAPES = ("box", "cylinder", "sphere")  # one training scan of each, in the frame
XS = (-1.5, 0.0, 1.5)                   # 1.5 m apart, all 3 m in front of the camera
Z = 3.0


def floor_points(rng):
    """A floor 1.2 m below the camera (camera frame: y down), 5 x 5 m at 2 cm, 3 mm of noise."""
    x, z = np.meshgrid(np.arange(-2.5, 2.5, 0.02), np.arange(1.0, 6.0, 0.02))
    y = 1.2 + rng.normal(0.0, 0.003, x.shape)
    return np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1).astype(np.float32)


def standing(scan, x):
    """A scan moved to stand at (x, Z) on that floor, its lowest point 5 cm above it."""
    lo, hi = scan.min(axis=0), scan.max(axis=0)
    centre = (lo + hi) / 2
    shift = np.array([x - centre[0], 1.15 - hi[1], Z - centre[2]], dtype=np.float32)
    return (scan + shift).astype(np.float32)


@pytest.fixture(scope="module")
def frame(data):
    """(N, 3) float32: the floor, the shapes, and a NaN row after every 10th point; with the index
    range of each shape's points and the end of the floor's rows."""
    rng = np.random.default_rng(8)
    parts, ranges = [floor_points(rng)], []
    start = len(parts[0])
    for shape, x in zip(SHAPES, XS):
        scan = ironbag.read_cloud(sorted((data["shapes"] / shape).rglob("*.pcd"))[0])
        parts.append(standing(scan, x))
        ranges.append((start, start + len(scan)))
        start += len(scan)
    points = np.concatenate(parts)
    # A NaN row after every 10th point; each shape's range follows its points.
    at = np.arange(10, len(points) + 1, 10)
    source = np.insert(np.arange(len(points)), at, -1)  # the index in `points` of each row, -1: NaN
    with_nan = np.insert(points, at, np.nan, axis=0)
    moved = [tuple(np.flatnonzero((source >= a) & (source < b))[[0, -1]] + [0, 1]) for a, b in ranges]
    floor_end = int(np.flatnonzero(source == len(parts[0]) - 1)[0]) + 1
    return with_nan, moved, floor_end


def write_pcd(path, points):
    """A binary PCD of every point in order, NaN kept (as read_frame reads it)."""
    n = len(points)
    header = (f"# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n")
    path.write_bytes(header.encode() + np.ascontiguousarray(points, dtype="<f4").tobytes())


def test_objects_are_the_shapes_and_their_points(model, frame):
    points, ranges, floor_end = frame
    scene = ironbag.segment(points, model, reject=False)
    assert len(scene.objects) == len(SHAPES) == len(scene)
    assert scene.point_cluster.shape == scene.point_label.shape == (len(points),)
    assert scene.point_cluster.dtype == scene.point_label.dtype == np.int32
    assert scene.input_points == len(points)
    assert scene.finite_points == np.isfinite(points).all(axis=1).sum()
    # The floor: y = 1.2 below the camera, its points background.
    assert scene.floor is not None
    assert abs(abs(scene.floor["normal"][1]) - 1) < 0.01 and abs(scene.floor["offset"] - 1.2) < 0.01
    assert scene.floor_points > 0.95 * np.isfinite(points[:floor_end]).all(axis=1).sum()
    assert (scene.point_label[:floor_end] == -2).mean() > 0.99
    assert (scene.point_label[~np.isfinite(points).all(axis=1)] == -2).all()
    assert set(scene.seconds) == {"prepare", "floor", "ndt_map", "dbscan", "descriptors", "classify", "objects"}
    flat_cluster = scene.point_cluster.reshape(-1)
    for obj in scene.objects:
        assert obj.points.dtype == np.uint32 and len(obj.points) > 0
        assert (np.diff(obj.points.astype(np.int64)) > 0).all()  # increasing
        assert (scene.point_cluster[obj.points] == obj.id).all()
        assert (scene.point_label[obj.points] == obj.label_index).all()
        assert (flat_cluster == obj.id).sum() == len(obj.points)
        # Each object is one shape, at its place, standing 5 cm above the floor.
        shape = [s for s, (a, b) in enumerate(ranges) if a <= obj.points[0] < b]
        assert len(shape) == 1
        a, b = ranges[shape[0]]
        assert ((obj.points >= a) & (obj.points < b)).all()
        assert abs(obj.centroid[0] - XS[shape[0]]) < 0.3
        np.testing.assert_allclose(obj.centroid, np.nanmean(points[obj.points], axis=0), atol=1e-5)
        assert (obj.box_min <= obj.centroid).all() and (obj.centroid <= obj.box_max).all()
        low, high = obj.height_above_floor
        assert 0.04 < low < high
        assert obj.label == model.class_names[obj.label_index] and not obj.rejected
        assert obj.classification.label == obj.label and obj.classification.d2 == obj.d2
        assert obj.weights == obj.classification.weights and obj.nearest_class is not None


def test_scene_matches_the_command(data, model, frame, tmp_path):
    points, _, _ = frame
    pcd = tmp_path / "frame.pcd"
    write_pcd(pcd, points)
    out = run_cli("scene", "--json", "--no-reject", "--model", data["model"], pcd).stdout
    expected = json.loads(out)
    scene = ironbag.segment(points, model, reject=False)
    for field in ("finite_points", "floor_points", "cells"):
        assert getattr(scene, field) == expected[field], field
    assert expected["points"] == scene.input_points
    assert list(scene.floor["normal"]) == expected["floor"]["normal"]
    assert scene.floor["offset"] == expected["floor"]["offset"]
    assert set(scene.seconds) == set(expected["seconds"])
    assert len(scene.objects) == len(expected["objects"]) == len(SHAPES)
    for obj, want in zip(scene.objects, expected["objects"]):
        got = obj.to_dict()
        # The command prints doubles so that they parse back to the same bits: exact.
        for field in ("id", "label", "nearest_class", "described", "weights", "d2", "threshold", "rejected",
                      "cells", "descriptors", "points"):
            assert got[field] == want[field], field
        for field in ("centroid", "box_min", "box_max", "height_above_floor_m"):
            assert list(got[field]) == want[field], field


def test_organized_frames_give_organized_results(model, frame):
    points, _, _ = frame
    width = 200
    padded = np.concatenate([points, np.full((-len(points) % width, 3), np.nan, np.float32)])
    organized = padded.reshape(-1, width, 3)
    scene = ironbag.segment(organized, model, reject=False)
    flat = ironbag.segment(padded.astype(np.float64), model, reject=False)  # float64 too
    assert scene.point_cluster.shape == scene.point_label.shape == organized.shape[:2]
    np.testing.assert_array_equal(scene.point_cluster.reshape(-1), flat.point_cluster)
    np.testing.assert_array_equal(scene.point_label.reshape(-1), flat.point_label)
    assert [o.to_dict() for o in scene.objects] == [o.to_dict() for o in flat.objects]
    for obj in scene.objects:  # indices into the flattened frame
        assert (scene.point_cluster.reshape(-1)[obj.points] == obj.id).all()


@pytest.mark.parametrize("bad", [np.zeros((10, 2), np.float32), np.zeros((10,), np.float32),
                                 np.zeros((10, 3), np.int32), np.zeros((2, 3, 4), np.float64)])
def test_wrong_arrays_raise_value_error_naming_the_shape(model, bad):
    with pytest.raises(ValueError, match=r"\(N, 3\) or \(H, W, 3\) float32/float64"):
        ironbag.segment(bad, model)
    with pytest.raises(ValueError, match=r"\(N, 3\) or \(H, W, 3\)"):
        ironbag.ScenePipeline(model).process(bad)


def test_config(model, frame):
    with pytest.raises(ironbag.ConfigError, match="no_such_key"):
        ironbag.ScenePipeline(model, {"no_such_key": 1})
    with pytest.raises(ironbag.ConfigError, match="eps_m"):
        ironbag.segment(frame[0], model, config={"dbscan": {"eps_m": -1.0}})
    with pytest.raises(ValueError, match="up"):
        ironbag.segment(frame[0], model, up=(0, 1))
    defaults = ironbag.default_scene_config()
    assert defaults["reject"] is True and defaults["dbscan"]["eps_m"] == 0.125
    assert defaults["level_max_angle_deg"] == 50.0 and defaults["stacking"]["max_gap_m"] == 0.6
    with pytest.raises(ironbag.ConfigError, match="stacking.max_gap_m"):
        ironbag.ScenePipeline(model, {"stacking": {"max_gap_m": -1.0}})
    assert defaults["fragments"] == {"enabled": True, "max_cells": 30, "max_gap_m": 0.2}
    pipeline = ironbag.ScenePipeline(model, {"min_object_cells": 20, "up": [0, -1, 0]})
    assert pipeline.config["min_object_cells"] == 20 and pipeline.config["up"] == [0, -1, 0]
    assert pipeline.model is model
    # reject=True keeps the config's reject (off here); reject=False turns it off, as --no-reject.
    kept = ironbag.segment(frame[0], model, config={"reject": False})
    turned_off = ironbag.segment(frame[0], model, reject=False)
    assert [o.to_dict() for o in kept.objects] == [o.to_dict() for o in turned_off.objects]
    assert not any(o.rejected for o in kept.objects)
    no_floor = ironbag.segment(frame[0], model, remove_floor=False)
    assert no_floor.floor is None and no_floor.floor_points == 0


def test_a_reused_pipeline_gives_fresh_results_and_keeps_old_ones(model, frame):
    points, _, _ = frame
    other = points[: len(points) // 2].copy()  # the floor's first half, no object
    pipeline = ironbag.ScenePipeline(model, {"reject": False})
    first = pipeline.process(points)
    snapshot = ([o.to_dict() for o in first.objects], first.point_cluster.copy(), first.point_label.copy(),
                [o.points.copy() for o in first.objects])
    second = pipeline.process(other)
    third = pipeline.process(points)
    fresh_other = ironbag.ScenePipeline(model, {"reject": False}).process(other)
    fresh = ironbag.segment(points, model, reject=False)
    # Each frame as a fresh pipeline gives it.
    assert [o.to_dict() for o in second.objects] == [o.to_dict() for o in fresh_other.objects]
    np.testing.assert_array_equal(second.point_cluster, fresh_other.point_cluster)
    for scene in (first, third):
        assert [o.to_dict() for o in scene.objects] == [o.to_dict() for o in fresh.objects]
        np.testing.assert_array_equal(scene.point_cluster, fresh.point_cluster)
        np.testing.assert_array_equal(scene.point_label, fresh.point_label)
    # The first result is unchanged by the frames after it, and its arrays are read-only.
    assert [o.to_dict() for o in first.objects] == snapshot[0]
    np.testing.assert_array_equal(first.point_cluster, snapshot[1])
    np.testing.assert_array_equal(first.point_label, snapshot[2])
    for obj, kept in zip(first.objects, snapshot[3]):
        np.testing.assert_array_equal(obj.points, kept)
    assert not first.point_cluster.flags.writeable
    # A result outlives its pipeline (and keeps what it needs).
    objects = first.objects
    del pipeline, first
    assert [o.to_dict() for o in objects] == snapshot[0]


def test_empty_and_all_nan_frames_give_no_objects(model):
    for points in (np.zeros((0, 3), np.float32), np.full((100, 3), np.nan), np.full((4, 5, 3), np.nan, np.float32)):
        scene = ironbag.segment(points, model)
        assert scene.objects == [] and scene.floor is None and scene.finite_points == 0
        assert scene.point_label.shape == points.shape[:-1] and (scene.point_label == -2).all()
        assert (scene.point_cluster == -1).all()
    with pytest.raises(TypeError):
        ironbag.ScenePipeline(None)


def test_threads_share_the_model_and_a_pipeline(model, frame):
    points, _, _ = frame
    expected = [o.to_dict() for o in ironbag.segment(points, model).objects]
    shared = ironbag.ScenePipeline(model)
    with ThreadPoolExecutor(4) as pool:
        own = list(pool.map(lambda _: ironbag.ScenePipeline(model).process(points), range(4)))
        one = list(pool.map(lambda _: shared.process(points), range(4)))  # one frame at a time
    for scene in own + one:
        assert [o.to_dict() for o in scene.objects] == expected
