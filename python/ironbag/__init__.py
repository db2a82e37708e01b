"""IRON-BAG: classify humans and objects in depth data.

Point cloud -> NDT map -> IRON descriptors -> bag-of-words signature -> weighted kNN ->
outlier rejection (Schmiedel & Gross, "IRON-BAG: Fast Classification of Humans and Objects in
3D NDT-Maps using Structural Signatures"), over the C++ library ironbag.

Arrays go in and out as numpy arrays: clouds are (N, 3) or organized (H, W, 3) float32/float64
arrays in metres (NaN points skipped; :func:`segment` keeps them in place), results are float32
arrays that own the library's buffers.

>>> import ironbag
>>> model = ironbag.train_folder("/data/shapes")          # DIR/<class>/<object>/<scan>.pcd
>>> result = model.classify(ironbag.read_cloud("scan.pcd"))
>>> result.label, result.weights                          # label None: rejected as unknown
>>> scene = ironbag.segment(frame, model, up=(0, -1, 0))   # a whole (H, W, 3) depth frame
>>> [(o.label, o.centroid) for o in scene.objects], scene.point_cluster   # (H, W) object ids

Errors: every library error is an :class:`Error`; file errors (:class:`IoError`) are also
``OSError``, format, model-file, input and config errors (:class:`FormatError`,
:class:`ModelFileError`, :class:`InputError`, :class:`ConfigError`) are also ``ValueError``.
"""

from ._ironbag import (
    Classification,
    ConfigError,
    Dataset,
    Error,
    FormatError,
    InputError,
    IoError,
    Model,
    ModelFileError,
    NdtMap,
    Scene,
    SceneObject,
    ScenePipeline,
    __version__,
    default_config,
    default_scene_config,
    iron_descriptors,
    list_dataset,
    ndt_map,
    read_cloud,
    segment,
    standardise,
    train,
    train_folder,
)

__all__ = [
    "Classification",
    "ConfigError",
    "Dataset",
    "Error",
    "FormatError",
    "InputError",
    "IoError",
    "Model",
    "ModelFileError",
    "NdtMap",
    "Scene",
    "SceneObject",
    "ScenePipeline",
    "__version__",
    "default_config",
    "default_scene_config",
    "iron_descriptors",
    "list_dataset",
    "ndt_map",
    "read_cloud",
    "segment",
    "standardise",
    "train",
    "train_folder",
]
