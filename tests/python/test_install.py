"""cmake --install puts the package in the prefix's site-packages, where it finds its libraries
(RPATH) and the bundled model (PREFIX/share/catf/models) without the build tree."""

import os
import subprocess
import sys

import pytest

from conftest import BUILD, DEMO_MAP

CHECK = """
import sys, catf
assert catf.__file__.startswith(sys.argv[1]), catf.__file__
index = catf.GridIndex.build(catf.load_map(sys.argv[2]))
assert index.drivable(0.0, 0.0) and not index.drivable(100.0, 100.0)
model = catf.Predictor.load()
assert model.path.startswith(sys.argv[1] + "/share/catf/models/"), model.path
print("ok", catf.__file__)
"""


def test_installed_package_imports_and_finds_its_model(tmp_path):
    if not (BUILD / "cmake_install.cmake").exists():
        pytest.skip(f"no build tree at {BUILD}")
    prefix = tmp_path / "prefix"
    done = subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(prefix)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    packages = list(prefix.glob("lib/python3*/*-packages/catf/__init__.py"))
    assert len(packages) == 1, f"no catf package under {prefix}/lib/python3*/"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "CATF_MODEL_DIR", "LD_LIBRARY_PATH")}
    env["PYTHONPATH"] = str(packages[0].parent.parent)
    done = subprocess.run([sys.executable, "-c", CHECK, str(prefix), str(DEMO_MAP)], cwd=tmp_path, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("ok")
