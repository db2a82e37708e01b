"""Type stubs of the ironbag package (the extension ironbag._ironbag, re-exported).

Clouds are (N, 3) or organized (H, W, 3) float32/float64 arrays in metres; points with a NaN or
infinite coordinate are skipped (segment and ScenePipeline keep them in place, on no object).
Anything else raises ValueError naming the expected shape.

Exceptions::

    Exception
    └── Error                       every library error
        ├── IoError (OSError)       a file cannot be opened, read or written
        ├── FormatError (ValueError) a file's content breaks its format
        │   └── ModelFileError      a corrupt, truncated or future model file
        ├── InputError (ValueError) input that cannot be processed (no descriptor, ...)
        └── ConfigError (ValueError) a bad config field (the message names it)
"""

import os
from typing import Any, Callable, Iterable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike[str]]
Points = npt.NDArray[Union[np.float32, np.float64]]
Config = dict[str, Any]
Progress = Callable[[str, int, int], Any]

# ---- errors ----------------------------------------------------------------------------------

class Error(Exception):
    """Base of every error of the ironbag library; ``str(e)`` is the library's message."""

class IoError(Error, OSError):
    """A file cannot be opened, read or written; ``filename`` is the file."""

class FormatError(Error, ValueError):
    """A file's content breaks its format (bad header, truncated data, unknown extension)."""

    filename: Optional[str]

class ModelFileError(FormatError):
    """A model file that is corrupt, truncated, of a future version or not a model."""

class InputError(Error, ValueError):
    """Input that cannot be processed: no IRON descriptor, a class with too few clouds."""

class ConfigError(Error, ValueError):
    """A config value out of range, of the wrong type, or an unknown key (named)."""

# ---- config, io ------------------------------------------------------------------------------

def default_config() -> dict[str, Any]:
    """Every parameter with its default (the paper's), nested as the ``--config`` JSON."""

def read_cloud(path: PathLike, intrinsics: Optional[dict[str, float]] = None) -> npt.NDArray[np.float32]:
    """Reads a .pcd/.ply/.xyz/.txt/.png (16-bit depth) file as an (N, 3) float32 array.

    ``intrinsics`` (fx, fy, cx, cy, depth_scale_m) applies to a depth PNG without a sidecar.
    Raises IoError (OSError) or FormatError (ValueError).
    """

class Dataset:
    """A data set folder ``DIR/<class>/<object>/<scan>.<ext>``, from :func:`list_dataset`."""

    @property
    def root(self) -> str: ...
    @property
    def classes(self) -> list[str]:
        """The class names, sorted."""
    @property
    def scans(self) -> list[Tuple[str, str, str]]:
        """(path, class name, "<class>/<object>") of every scan, sorted by path."""
    @property
    def ups(self) -> list[Optional[Tuple[float, float, float]]]:
        """Each scan's up from its folder's manifest (None where it gives none), as ``scans``."""
    def __len__(self) -> int: ...

def list_dataset(path: PathLike) -> Dataset:
    """Lists a data set folder; IoError when it is not a directory or holds no scan."""

# ---- stages ----------------------------------------------------------------------------------

class NdtMap:
    """An NDT map (docs/method.md §1); the arrays are read-only views of the map."""

    @property
    def cell_size(self) -> float:
        """Edge of a cell [m]."""
    @property
    def means(self) -> npt.NDArray[np.float64]:
        """(M, 3) mean of each cell's points [m]."""
    @property
    def covariances(self) -> npt.NDArray[np.float64]:
        """(M, 3, 3) covariance of each cell's points (divided by the count)."""
    @property
    def counts(self) -> npt.NDArray[np.int32]:
        """(M,) points counted per cell."""
    @property
    def indices(self) -> npt.NDArray[np.int32]:
        """(M, 3) integer voxel coordinates of each cell."""
    def __len__(self) -> int: ...

def ndt_map(
    points: Points, cell_size: Optional[float] = None, config: Optional[Config] = None, seed: int = 0
) -> NdtMap:
    """The NDT map of a cloud; ``cell_size`` [m] defaults to config's ndt.cell_size_m (0.05)."""

def iron_descriptors(
    source: Union[Points, NdtMap], config: Optional[Config] = None, standardise: bool = False
) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.int32]]:
    """IRON descriptors (D, 48) of a cloud or NDT map, and the NDT cell (D,) of each."""

def standardise(descriptors: npt.ArrayLike) -> npt.NDArray[np.float32]:
    """Each row minus its mean, over its standard deviation (docs/method.md §3)."""

# ---- classification --------------------------------------------------------------------------

class Classification:
    """The result of :meth:`Model.classify`; the fields of ``ironbag classify --json``."""

    @property
    def label(self) -> Optional[str]:
        """The class, or None when rejected as unknown."""
    @property
    def label_index(self) -> int:
        """Index of ``label`` in ``Model.class_names``; -1 when unknown."""
    @property
    def nearest_class(self) -> str:
        """The kNN winner, before rejection."""
    @property
    def nearest_index(self) -> int: ...
    @property
    def weights(self) -> dict[str, float]:
        """kNN weight or linear-classifier probability of every class."""
    @property
    def d2(self) -> float:
        """Squared Mahalanobis distance to ``nearest_class``."""
    @property
    def threshold(self) -> float:
        """The model's rejection threshold."""
    @property
    def score(self) -> float:
        """What the rejection compares with ``threshold`` (d2, or the neighbour distance)."""
    @property
    def rejected(self) -> bool: ...
    @property
    def background(self) -> float:
        """A model with a background: the probability the cloud is background; 0 otherwise."""
    @property
    def cells(self) -> int:
        """NDT cells of the cloud."""
    @property
    def descriptors(self) -> int:
        """IRON descriptors of the cloud."""
    @property
    def signature(self) -> npt.NDArray[np.float32]:
        """(K,) the cloud's signature (read-only)."""
    @property
    def shape(self) -> npt.NDArray[np.float32]:
        """(S,) the cloud's shape features (S = 89 by default; read-only; empty without them)."""
    def to_dict(self) -> dict[str, Any]:
        """The ``classify --json`` fields; ``label`` is ``"unknown"`` when rejected."""

class Model:
    """A trained model; immutable, shared between threads (each gets its own classifier)."""

    @staticmethod
    def load(path: PathLike) -> Model:
        """Loads a model file; IoError (OSError) or ModelFileError (ValueError)."""
    def save(self, path: PathLike) -> None:
        """Writes the model file atomically; IoError when it cannot."""
    @property
    def class_names(self) -> list[str]: ...
    @property
    def config(self) -> dict[str, Any]:
        """The parameters the model was trained with."""
    @property
    def num_signatures(self) -> int: ...
    @property
    def words(self) -> int:
        """K, the code book's size (a signature's length)."""
    @property
    def descriptor_dim(self) -> int: ...
    @property
    def whitened_dim(self) -> int: ...
    @property
    def background(self) -> bool:
        """Trained with a background, things of no class it refuses as unknown."""
    @property
    def threshold(self) -> float: ...
    @property
    def signatures(self) -> npt.NDArray[np.float32]:
        """(num_signatures, K) training signatures (read-only)."""
    @property
    def labels(self) -> npt.NDArray[np.int32]:
        """(num_signatures,) class index of each training signature (read-only)."""
    @property
    def codebook(self) -> npt.NDArray[np.float32]:
        """(K, whitened_dim) code words (read-only)."""
    @property
    def train_report(self) -> Optional[dict[str, Any]]:
        """What training reported; None for a loaded model."""
    def classify(self, points: Points, reject: bool = True, up: Optional[Sequence[float]] = None) -> Classification:
        """Classifies one cloud (releases the GIL); InputError when it gives no descriptor."""
    def classify_many(
        self, clouds: Iterable[Points], reject: bool = True, threads: int = 0
    ) -> list[Classification]:
        """Classifies many clouds in parallel; the results of :meth:`classify` on each."""
    def classify_signature(
        self, signature: npt.ArrayLike, reject: bool = True, shape: Optional[npt.ArrayLike] = None
    ) -> Classification:
        """The classifier and the outlier test of a (K,) signature (and its shape features)."""
    def signature(self, points: Points) -> npt.NDArray[np.float32]:
        """The (K,) signature of a cloud."""
    def encode(self, descriptors: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """The (K,) signature of (D, descriptor_dim) standardised descriptors."""
    def _time_classify(self, points: Points, repeat: int = 1000, reject: bool = True) -> npt.NDArray[np.float64]:
        """Benchmark helper: seconds of each of ``repeat`` C++ classifications."""

# ---- training --------------------------------------------------------------------------------

def train(
    clouds: Sequence[Points],
    labels: Sequence[str],
    config: Optional[Config] = None,
    threads: int = 0,
    progress: Optional[Progress] = None,
    objects: Optional[Sequence[str]] = None,
    ups: Optional[Sequence[Optional[Sequence[float]]]] = None,
    background: Optional[Sequence[Points]] = None,
) -> Model:
    """Trains on clouds in memory; the classes are the distinct labels, sorted."""

def train_folder(
    path: PathLike,
    config: Optional[Config] = None,
    threads: int = 0,
    progress: Optional[Progress] = None,
    background: Optional[PathLike] = None,
) -> Model:
    """Trains on a data set folder, as ``ironbag train --data`` does."""

# ---- scenes ----------------------------------------------------------------------------------

def default_scene_config() -> dict[str, Any]:
    """Every setting of the frame pipeline with its default, as the ``scene --config`` JSON."""

class SceneObject:
    """One object of a frame (an object of ``ironbag scene --json``); an immutable copy."""

    @property
    def id(self) -> int:
        """0, 1, ...; the value of ``Scene.point_cluster`` at its points."""
    @property
    def label(self) -> Optional[str]:
        """The class, or None when unknown (rejected, or no descriptor)."""
    @property
    def label_index(self) -> int:
        """Index of ``label`` in ``Model.class_names``; -1 when unknown."""
    @property
    def nearest_class(self) -> Optional[str]:
        """The best class before rejection; None without a descriptor."""
    @property
    def weights(self) -> dict[str, float]:
        """kNN weight or linear-classifier probability of every class."""
    @property
    def d2(self) -> float:
        """Squared Mahalanobis distance to ``nearest_class``."""
    @property
    def threshold(self) -> float:
        """The model's rejection threshold."""
    @property
    def rejected(self) -> bool: ...
    @property
    def described(self) -> bool:
        """Its cells gave at least one IRON descriptor."""
    @property
    def descriptors(self) -> int: ...
    @property
    def classification(self) -> Classification:
        """Its classification (a copy), with the signature."""
    @property
    def centroid(self) -> npt.NDArray[np.float64]:
        """(3,) mean of its points, camera frame [m]."""
    @property
    def box_min(self) -> npt.NDArray[np.float64]:
        """(3,) low corner of its points' axis-aligned box [m]."""
    @property
    def box_max(self) -> npt.NDArray[np.float64]:
        """(3,) high corner of its points' axis-aligned box [m]."""
    @property
    def height_above_floor(self) -> Optional[Tuple[float, float]]:
        """Lowest and highest height of its points above the floor [m]; None without a floor."""
    @property
    def cells(self) -> int:
        """Its NDT cells."""
    @property
    def points(self) -> npt.NDArray[np.uint32]:
        """(P,) indices of its points into the input's points, flattened order (read-only)."""
    def to_dict(self) -> dict[str, Any]:
        """The fields of an object of ``scene --json``; ``label`` is ``"unknown"`` when unknown."""

class Scene:
    """A frame split into objects; an immutable copy, valid after the pipeline's next frame."""

    @property
    def objects(self) -> list[SceneObject]: ...
    @property
    def point_cluster(self) -> npt.NDArray[np.int32]:
        """Object id of each point ((N,) or (H, W), as the input); -1 on no object (read-only)."""
    @property
    def point_label(self) -> npt.NDArray[np.int32]:
        """Class index of each point's object; -1 unknown, -2 on no object (read-only)."""
    @property
    def floor(self) -> Optional[dict[str, Any]]:
        """The floor plane (``normal`` (3,), ``offset``) when found."""
    @property
    def walls(self) -> list[dict[str, Any]]:
        """The walls removed, as ``floor``."""
    @property
    def seconds(self) -> dict[str, float]:
        """Wall time of each stage [s], named as ``scene --json`` prints them."""
    @property
    def total_seconds(self) -> float: ...
    @property
    def input_points(self) -> int: ...
    @property
    def finite_points(self) -> int: ...
    @property
    def floor_points(self) -> int: ...
    @property
    def wall_points(self) -> int: ...
    @property
    def cells(self) -> int:
        """NDT cells of the frame after the floor and walls are removed."""
    def __len__(self) -> int: ...

class ScenePipeline:
    """The frame pipeline of ``ironbag scene``, reused frame to frame; keeps the model alive."""

    def __init__(self, model: Model, config: Optional[Config] = None) -> None:
        """``config``: any subset of :func:`default_scene_config`; ConfigError names a bad field."""
    def process(self, points: Points) -> Scene:
        """One (N, 3) or (H, W, 3) frame, NaN points kept in place (releases the GIL)."""
    @property
    def config(self) -> dict[str, Any]: ...
    @property
    def model(self) -> Model: ...

def segment(
    points: Points,
    model: Model,
    config: Optional[Config] = None,
    up: Optional[Sequence[float]] = None,
    reject: bool = True,
    remove_floor: bool = True,
) -> Scene:
    """One frame through a fresh :class:`ScenePipeline`; ``reject``/``remove_floor`` False turn them off."""
