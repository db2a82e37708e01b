"""numpy at the boundary: shapes, dtypes, layouts, NaNs, empty clouds, views; the stages alone."""

import numpy as np
import pytest

import ironbag

SHAPE_MESSAGE = "points must be an (N, 3) or (H, W, 3) float32/float64 array, got "


@pytest.mark.parametrize(
    "bad, described",
    [
        (np.zeros((5, 2), np.int64), "(5, 2) int64"),
        (np.zeros((5, 2), np.float32), "(5, 2) float32"),
        (np.zeros((5, 3), np.int32), "(5, 3) int32"),
        (np.zeros((5, 3), np.float16), "(5, 3) float16"),
        (np.zeros(12, np.float32), "(12,) float32"),
        (np.zeros((2, 2, 2, 3), np.float32), "(2, 2, 2, 3) float32"),
        ([[1, 2, 3]], "(1, 3) int64"),
    ],
)
def test_wrong_shape_or_dtype_is_refused_naming_the_expected_shape(model, bad, described):
    for call in (model.classify, model.signature, ironbag.ndt_map, ironbag.iron_descriptors):
        with pytest.raises(ValueError) as e:
            call(bad)
        assert str(e.value) == SHAPE_MESSAGE + described
        assert not isinstance(e.value, ironbag.Error)  # a mistake of the caller, not of the data
    with pytest.raises(ValueError, match=r"^clouds\[1\] must be an \(N, 3\)"):
        model.classify_many([np.zeros((4, 3), np.float32), bad])
    with pytest.raises(ValueError, match=r"^clouds\[0\] must be an \(N, 3\)"):
        ironbag.train([bad, bad], ["a", "a"])


def unaligned(points):
    buffer = np.zeros(points.nbytes + 1, np.uint8)
    view = buffer[1:].view(np.float32).reshape(points.shape)
    view[:] = points
    assert not view.flags.aligned
    return view


def test_float64_and_any_layout_give_the_float32_result(model, cloud):
    # A C-contiguous float32 array is read in place, the others are copied: the same result.
    expected = model.classify(cloud).to_dict()
    variants = {
        "unaligned": unaligned(cloud),
        "float64": cloud.astype(np.float64),
        "fortran": np.asfortranarray(cloud),
        "strided": np.repeat(cloud, 2, axis=0)[::2],
        "reversed columns view": cloud[:, ::-1][:, ::-1],
        "xyz of a wider array": np.hstack([cloud, np.ones((len(cloud), 2), np.float32)])[:, :3],
        "list": cloud.tolist(),
    }
    for name, points in variants.items():
        assert model.classify(points).to_dict() == expected, name
        np.testing.assert_array_equal(model.signature(points), model.signature(cloud))
        np.testing.assert_array_equal(ironbag.ndt_map(points).means, ironbag.ndt_map(cloud).means)
    before = cloud.copy()
    model.classify(cloud)
    np.testing.assert_array_equal(cloud, before)  # read, never written


def test_nan_points_are_skipped_like_the_readers_skip_them(model, cloud):
    # An organized (H, W, 3) cloud with NaN and infinite holes gives the result of its finite points.
    h, w = 20, (len(cloud) + 19) // 20 + 3
    grid = np.full((h * w, 3), np.nan, np.float32)
    holes = np.zeros(h * w, bool)
    holes[np.random.default_rng(3).choice(h * w, h * w - len(cloud), replace=False)] = True
    grid[~holes] = cloud
    grid[np.flatnonzero(holes)[::2], 1] = np.inf  # some holes are infinite in one coordinate only
    organized = grid.reshape(h, w, 3)
    assert model.classify(organized).to_dict() == model.classify(cloud).to_dict()
    # A double beyond float range is infinite once converted, so skipped too.
    far = np.vstack([cloud.astype(np.float64), [[1e300, 0.0, 0.0]]])
    assert model.classify(far).to_dict() == model.classify(cloud).to_dict()
    np.testing.assert_array_equal(ironbag.ndt_map(organized).means, ironbag.ndt_map(cloud).means)


@pytest.mark.parametrize(
    "points",
    [np.zeros((0, 3), np.float32), np.full((100, 3), np.nan), np.full((4, 5, 3), np.nan, np.float32),
     np.zeros((3, 3), np.float32)],
    ids=["empty", "all NaN", "organized all NaN", "three points"],
)
def test_a_cloud_without_descriptor_raises_the_librarys_input_error(model, points):
    with pytest.raises(ironbag.InputError, match="the cloud gives no IRON descriptor") as e:
        model.classify(points)
    assert isinstance(e.value, ValueError)
    with pytest.raises(ironbag.InputError):
        model.signature(points)
    assert len(ironbag.ndt_map(points)) == 0
    descriptors, cells = ironbag.iron_descriptors(points)
    assert descriptors.shape == (0, 48) and cells.shape == (0,)


def test_results_are_arrays_without_copies(model, cloud, data):
    assert cloud.dtype == np.float32 and cloud.shape[1] == 3 and cloud.flags.c_contiguous
    assert not cloud.flags.owndata and cloud.flags.writeable  # the reader's buffer, handed over
    for view in (model.signatures, model.labels, model.codebook):
        assert not view.flags.owndata and not view.flags.writeable
        with pytest.raises(ValueError):
            view[0] = 0
    assert model.signatures.shape == (model.num_signatures, model.words)
    assert model.labels.shape == (model.num_signatures,)
    assert model.codebook.shape == (model.words, model.whitened_dim)
    # A view keeps its model alive.
    signatures = ironbag.Model.load(data["model"]).signatures
    np.testing.assert_array_equal(signatures, model.signatures)
    result = model.classify(cloud)
    assert result.signature.shape == (model.words,) and not result.signature.flags.writeable
    assert result.signature.sum() == pytest.approx(1.0, abs=1e-5)


def reference_ndt(points, cell, min_points):
    """The NDT map the slow obvious way: group the points by voxel, mean and covariance (/N)."""
    p = points.astype(np.float64)
    voxels = np.floor(p * (1.0 / cell)).astype(np.int64)
    keys, first, inverse, counts = np.unique(voxels, axis=0, return_index=True, return_inverse=True,
                                             return_counts=True)
    order = np.argsort(first)  # the library keeps the cells in order of their first point
    means, covs, kept_keys, kept_counts = [], [], [], []
    for k in order:
        if counts[k] < min_points:
            continue
        q = p[inverse.ravel() == k]
        means.append(q.mean(axis=0))
        covs.append(np.cov(q.T, bias=True))
        kept_keys.append(keys[k])
        kept_counts.append(counts[k])
    return np.array(means), np.array(covs), np.array(kept_keys), np.array(kept_counts)


@pytest.mark.parametrize("cell", [0.05, 0.1])
def test_ndt_map_equals_a_reference(cloud, cell):
    ndt = ironbag.ndt_map(cloud, cell_size=cell)
    means, covs, keys, counts = reference_ndt(cloud, cell, min_points=5)
    assert ndt.cell_size == cell and len(ndt) == len(means)
    assert ndt.means.shape == (len(ndt), 3) and ndt.covariances.shape == (len(ndt), 3, 3)
    np.testing.assert_array_equal(ndt.indices, keys)
    np.testing.assert_array_equal(ndt.counts, counts)
    np.testing.assert_allclose(ndt.means, means, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ndt.covariances, covs, rtol=0, atol=1e-9)
    assert not ndt.means.flags.writeable


def test_ndt_config_fields_apply(cloud):
    config = {"ndt": {"cell_size_m": 0.1, "min_points_per_cell": 50}}
    ndt = ironbag.ndt_map(cloud, config=config)
    assert ndt.cell_size == 0.1 and ndt.counts.min() >= 50
    assert ironbag.ndt_map(cloud, cell_size=0.2, config=config).cell_size == 0.2
    with pytest.raises(ironbag.ConfigError, match="cell_size_m"):
        ironbag.ndt_map(cloud, cell_size=-1.0)


def test_the_stages_alone_give_the_classifiers_signature(model, cloud):
    ndt = ironbag.ndt_map(cloud, config=model.config)
    descriptors, cells = ironbag.iron_descriptors(ndt, config=model.config)
    assert descriptors.shape == (len(cells), model.descriptor_dim) and descriptors.dtype == np.float32
    assert cells.dtype == np.int32 and 0 <= cells.min() and cells.max() < len(ndt)
    from_points, cells_from_points = ironbag.iron_descriptors(cloud, config=model.config)
    np.testing.assert_array_equal(from_points, descriptors)
    np.testing.assert_array_equal(cells_from_points, cells)
    # Each of the two D x A histograms sums to 1.
    np.testing.assert_allclose(descriptors.reshape(len(cells), 2, -1).sum(axis=2), 1.0, atol=1e-5)
    standardised = ironbag.standardise(descriptors)
    np.testing.assert_allclose(standardised.mean(axis=1), 0.0, atol=1e-5)
    np.testing.assert_array_equal(
        standardised, ironbag.iron_descriptors(cloud, config=model.config, standardise=True)[0])
    signature = model.encode(standardised)
    np.testing.assert_array_equal(signature, model.signature(cloud))
    result = model.classify(cloud)
    np.testing.assert_array_equal(result.signature, signature)
    alone = model.classify_signature(signature, shape=result.shape)
    assert (alone.weights, alone.d2, alone.label) == (result.weights, result.d2, result.label)
    assert alone.cells == 0 and result.cells == len(ndt) and result.descriptors == len(cells)


def test_stage_inputs_are_checked(model):
    with pytest.raises(ValueError, match=r"descriptors must be a \(D, 48\) float32 array, got \(3, 47\) float32"):
        model.encode(np.zeros((3, 47), np.float32))
    with pytest.raises(ironbag.InputError, match="no descriptor"):
        model.encode(np.zeros((0, 48), np.float32))
    with pytest.raises(ValueError, match=rf"signature must be a \({model.words},\) float32 array"):
        model.classify_signature(np.zeros(model.words + 1, np.float32))
