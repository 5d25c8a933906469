"""Shared fixtures: the repository, the `radiant` command to compare with,
and small meshes written by our own code."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def cli():
    """Runs the `radiant` command (RADIANT_BIN, else the release build):
    returns (exit code, stdout, stderr)."""
    binary = pathlib.Path(os.environ.get("RADIANT_BIN", REPO / "target" / "release" / "radiant"))
    if not binary.is_file():
        pytest.fail(f"{binary} is missing: build it with `cargo build --release -p radiant-cli` or set RADIANT_BIN")

    def run(*args, cwd=None):
        done = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=300)
        return done.returncode, done.stdout, done.stderr

    return run


def unit_square(z, up):
    """The unit square [0,1]^2 at height z, facing +z (up) or -z."""
    corners = np.array([[0, 0, z], [1, 0, z], [1, 1, z], [0, 1, z]], dtype=float)
    return corners if up else corners[::-1]


def write_obj(path, faces_by_group):
    """Writes an OBJ of {group: [corner arrays]}; returns the path."""
    lines, count = [], 0
    for group, faces in faces_by_group.items():
        lines.append(f"g {group}")
        for corners in faces:
            lines += [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in corners]
            lines.append("f " + " ".join(str(count + k + 1) for k in range(len(corners))))
            count += len(corners)
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def plates_obj(tmp_path):
    """Two directly opposed unit squares one unit apart, facing each other."""
    return write_obj(tmp_path / "plates.obj", {"bottom": [unit_square(0.0, True)], "top": [unit_square(1.0, False)]})
