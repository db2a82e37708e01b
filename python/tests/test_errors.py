"""Library errors arrive as Python exceptions of the documented types, with the library's message
(compared with what the ironbag command prints for the same error)."""

import json

import numpy as np
import pytest

import ironbag
from conftest import run_cli

CLI_ERROR = "ironbag: error: "


def cli_message(*args):
    """The library's message as the command prints it: the first error line, without its prefix."""
    result = run_cli(*args, check=False)
    assert result.returncode != 0
    line = next(l for l in result.stderr.splitlines() if l.startswith(CLI_ERROR))
    return line[len(CLI_ERROR):]


def test_the_hierarchy():
    for cls in (ironbag.IoError, ironbag.FormatError, ironbag.ModelFileError, ironbag.InputError,
                ironbag.ConfigError):
        assert issubclass(cls, ironbag.Error) and cls.__module__ == "ironbag"
    assert issubclass(ironbag.IoError, OSError) and not issubclass(ironbag.IoError, ValueError)
    for cls in (ironbag.FormatError, ironbag.ModelFileError, ironbag.InputError, ironbag.ConfigError):
        assert issubclass(cls, ValueError) and not issubclass(cls, OSError)
    assert issubclass(ironbag.ModelFileError, ironbag.FormatError)
    # Raised from Python they behave like their bases.
    assert str(ironbag.IoError("x.pcd: cannot open")) == "x.pcd: cannot open"
    assert str(ironbag.IoError(2, "No such file", "x.pcd")) == "[Errno 2] No such file: 'x.pcd'"


def test_a_missing_file_is_an_os_error(tmp_path, model):
    path = str(tmp_path / "missing.pcd")
    with pytest.raises(OSError) as e:
        ironbag.read_cloud(path)
    assert type(e.value) is ironbag.IoError and e.value.filename == path
    model_path = tmp_path / "model.ibm"
    model.save(model_path)
    assert str(e.value) == cli_message("classify", "--model", model_path, path)


def test_an_unknown_extension_and_a_broken_file_are_format_errors(tmp_path, model):
    model_path = tmp_path / "model.ibm"
    model.save(model_path)
    unknown = tmp_path / "cloud.obj"
    unknown.write_text("v 0 0 0\n")
    broken = tmp_path / "broken.pcd"
    broken.write_text("# .PCD v0.7\nVERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\n"
                      "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2\n")
    for path in (unknown, broken):
        with pytest.raises(ValueError) as e:
            ironbag.read_cloud(path)
        assert type(e.value) is ironbag.FormatError and not isinstance(e.value, OSError)
        assert e.value.filename == str(path)
        assert str(e.value) == cli_message("classify", "--model", model_path, path)


def test_model_file_errors(tmp_path, data):
    missing = tmp_path / "missing.ibm"
    with pytest.raises(ironbag.IoError) as e:
        ironbag.Model.load(missing)
    assert isinstance(e.value, OSError) and e.value.filename == str(missing)
    assert str(e.value) == cli_message("classify", "--model", missing, "x.pcd")
    with pytest.raises(ironbag.IoError, match="not a regular file"):
        ironbag.Model.load(tmp_path)

    good = data["model"].read_bytes()
    corrupt, truncated, other = tmp_path / "corrupt.ibm", tmp_path / "truncated.ibm", tmp_path / "other.ibm"
    corrupt.write_bytes(good[:100] + bytes([good[100] ^ 1]) + good[101:])
    truncated.write_bytes(good[: len(good) // 2])
    other.write_text("not a model at all, but long enough to have a header of some sort............\n")
    for path in (corrupt, truncated, other):
        with pytest.raises(ironbag.ModelFileError) as e:
            ironbag.Model.load(path)
        assert isinstance(e.value, ValueError) and not isinstance(e.value, OSError)
        assert e.value.filename == str(path)
        assert str(e.value) == cli_message("classify", "--model", path, "x.pcd")


def test_saving_where_one_cannot_is_an_io_error(tmp_path, model):
    target = tmp_path / "no" / "such" / "folder" / "m.ibm"
    with pytest.raises(ironbag.IoError) as e:
        model.save(target)
    assert isinstance(e.value, OSError) and e.value.filename == str(target)


def test_config_errors_name_the_field(tmp_path, data, cloud):
    for config, field in [({"knn": {"neighbours": 0}}, "knn.neighbours"), ({"knn": {"neighbors": 3}}, "knn.neighbors"),
                          ({"codebook": {"words": "many"}}, "codebook.words"), ({"sede": 1}, "sede"),
                          ({"outlier": {"p": 1.5}}, "outlier.p")]:
        with pytest.raises(ironbag.ConfigError) as e:
            ironbag.train_folder(data["shapes"], config=config)
        assert isinstance(e.value, ValueError) and field in str(e.value)
        file = tmp_path / "config.json"
        file.write_text(json.dumps(config))
        # The same message as the command's, whose origin is the file instead of "config".
        expected = cli_message("train", "--data", data["shapes"], "--out", tmp_path / "m.ibm", "--config", file)
        assert str(e.value) == expected.replace(str(file), "config", 1)
        with pytest.raises(ironbag.ConfigError, match=field.replace(".", r"\.")):
            ironbag.iron_descriptors(cloud, config=config)
    with pytest.raises(TypeError):
        ironbag.train_folder(data["shapes"], config=[("knn", 3)])


def test_input_errors(model, cloud):
    with pytest.raises(ironbag.InputError, match="class 'b' has 1 usable cloud"):
        ironbag.train([cloud, cloud, cloud], ["a", "a", "b"])
    with pytest.raises(ironbag.InputError, match=r"^training needs at least one class$"):
        ironbag.train([], [])
    with pytest.raises(ironbag.InputError, match=r"^clouds\[2\]: the cloud gives no IRON descriptor"):
        model.classify_many([cloud, cloud, np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32)])


def test_argument_errors(model, cloud, data):
    with pytest.raises(TypeError, match=r"labels\[1\] must be a class name \(str\), got int"):
        ironbag.train([cloud, cloud], ["a", 1])
    with pytest.raises(ValueError, match=r"clouds and labels differ in number \(2 and 1\)"):
        ironbag.train([cloud, cloud], ["a"])
    with pytest.raises(ValueError, match="threads must be >= 0"):
        model.classify_many([cloud], threads=-1)
    with pytest.raises(ValueError, match="threads must be >= 0"):
        ironbag.train_folder(data["shapes"], threads=-2)
    with pytest.raises(ValueError, match="intrinsics: unknown key 'f'"):
        ironbag.read_cloud("x.png", intrinsics={"f": 500.0})
    with pytest.raises(ironbag.IoError, match="not a directory"):
        ironbag.list_dataset(data["root"] / "nowhere")
    with pytest.raises(TypeError):
        ironbag.Model()


def test_progress_is_reported_and_its_errors_stop_training(data):
    events = []
    ironbag.train_folder(data["shapes"], config={"codebook": {"words": 10}},
                         progress=lambda stage, done, total: events.append((stage, done, total)))
    stages = [s for s, _, _ in events]
    assert stages[0] == "descriptors" and stages[-1] == "outliers"
    assert {"descriptors", "whitening", "kmeans", "signatures", "outliers"} <= set(stages)
    assert ("descriptors", len(ironbag.list_dataset(data["shapes"])), len(ironbag.list_dataset(data["shapes"]))) in events

    class Stop(Exception):
        pass

    def stop_at_kmeans(stage, done, total):
        if stage == "kmeans":
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        ironbag.train_folder(data["shapes"], progress=stop_at_kmeans)
