"""`cmake --install` puts the package where the interpreter imports it, and the installed copy
works on its own."""

import os
import pathlib
import subprocess
import sys
import sysconfig

import pytest

BUILD = os.environ.get("IRONBAG_BUILD_DIR")
INSTALL_DIR = os.environ.get("IRONBAG_PYTHON_INSTALL_DIR")
CMAKE = os.environ.get("IRONBAG_CMAKE", "cmake")
pytestmark = pytest.mark.skipif(not (BUILD and INSTALL_DIR), reason="needs the build tree (run by ctest)")


def test_the_install_folder_is_on_the_interpreters_path_under_its_prefix():
    # With the interpreter's own prefix (Debian: /usr/local), the package lands on sys.path.
    assert os.path.normpath(os.path.join(sysconfig.get_path("data"), INSTALL_DIR)) in map(os.path.normpath, sys.path)


def test_the_installed_package_imports_and_works(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run([CMAKE, "--install", BUILD, "--prefix", prefix, "--component", "python"], check=True,
                   capture_output=True)
    package = prefix / INSTALL_DIR / "ironbag"
    for name in ("__init__.py", "__init__.pyi", "py.typed"):
        assert (package / name).is_file(), name
    assert len(list(package.glob("_ironbag*.so"))) == 1
    env = dict(os.environ, PYTHONPATH=str(prefix / INSTALL_DIR))
    script = ("import ironbag, numpy as np; print(ironbag.__file__); "
              "print(len(ironbag.ndt_map(0.1 * np.random.default_rng(1).random((2000, 3), np.float32))))")
    # From a folder of its own: `python -c` imports from the working directory first.
    out = subprocess.run([sys.executable, "-c", script], env=env, cwd=tmp_path, check=True, capture_output=True,
                         text=True).stdout
    path, cells = out.split()
    assert pathlib.Path(path).resolve().is_relative_to(package.resolve()) and int(cells) > 0
