"""The bindings give the command's outputs bit for bit, and its messages."""

import csv
import shutil

import numpy as np
import pytest
import radiant


@pytest.mark.parametrize(
    ("method", "flags", "options"),
    [
        ("exact", [], {}),
        ("hybrid", ["--resolution", "40"], {"resolution": 40}),
        ("hemicube", ["--resolution", "40"], {"resolution": 40}),
        ("raycast", ["--samples", "2000", "--seed", "7"], {"samples": 2000, "seed": 7}),
    ],
)
def test_view_factors_equal_the_commands_npy(cli, tmp_path, method, flags, options):
    out = tmp_path / "F.npy"
    code, _, err = cli("viewfactors", "--builtin", "geometry2", "--method", method, *flags, "--output", out, "-q")
    assert code == 0, err
    F, names, _ = radiant.view_factors(radiant.builtin_mesh("geometry2"), method, **options)
    assert np.array_equal(F, np.load(out))
    assert names == (tmp_path / "F.names.txt").read_text().split("\n")[: len(names)]


def test_a_loaded_subdivided_mesh_equals_the_command(cli, plates_obj, tmp_path):
    out = tmp_path / "F.npy"
    code, _, err = cli("viewfactors", plates_obj, "--subdivide", "3", "--repair", "--output", out, "-q")
    assert code == 0, err
    F, _, report = radiant.view_factors(radiant.load_mesh(plates_obj), subdivide=3, repair=True)
    assert np.array_equal(F, np.load(out))
    assert report["patches"] == 18 and report["repair"] is not None


def test_sparse_equals_the_commands_npz(cli, tmp_path):
    scipy_sparse = pytest.importorskip("scipy.sparse")
    out = tmp_path / "F.npz"
    args = ("viewfactors", "--builtin", "cube", "--surfaces", "faces", "--subdivide", "2")
    code, _, err = cli(*args, "--threshold", "0.1", "--output", out, "-q")
    assert code == 0, err
    mesh = radiant.builtin_mesh("cube", surfaces="faces")
    F, _, _ = radiant.view_factors(mesh, subdivide=2, sparse=True, threshold=0.1)
    expected = scipy_sparse.load_npz(out)
    assert np.array_equal(F.indptr, expected.indptr)
    assert np.array_equal(F.indices, expected.indices)
    assert np.array_equal(F.data, expected.data)


def test_the_report_holds_the_commands_statistics(cli):
    code, out, err = cli("viewfactors", "--builtin", "cube", "--subdivide", "2", "--json", "-q")
    assert code == 0, err
    import json

    expected = json.loads(out)
    _, _, report = radiant.view_factors(radiant.builtin_mesh("cube"), subdivide=2)
    assert report["stats"] == expected["stats"]
    assert report["method"] == expected["method"] and report["patches"] == expected["patches"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {key: [row[key] for row in rows] for key in rows[0]}


@pytest.mark.parametrize("solver", ["direct", "gauss-seidel"])
def test_heat_equals_the_commands_csv(cli, repo, tmp_path, solver):
    case = repo / "examples" / "furnace" / "furnace.toml"
    out = tmp_path / "results.csv"
    code, _, err = cli("heat", case, "--method", solver, "--subdivide", "2", "--output", out, "-q")
    assert code == 0, err
    table, summary = radiant.heat(case, solver=solver, subdivide=2, frame=False)
    expected = read_csv(out)
    assert list(table) == list(expected)
    assert table["surface"] == expected["surface"]
    for column in list(expected)[1:]:
        # The CSV holds each float's shortest round-trip text: equal bits.
        assert np.array_equal(table[column], np.array(expected[column], dtype=float)), column
    assert summary["termination"] == "Converged"


def test_a_case_given_as_a_dict_solves_as_its_file(repo, tmp_path, monkeypatch):
    shutil.copy(repo / "examples" / "furnace" / "furnace.obj", tmp_path)
    monkeypatch.chdir(tmp_path)
    case = {
        "mesh": "furnace.obj",
        "defaults": {"emissivity": 0.4, "heat_flux": 0.0},
        "surface": [
            {"name": "burner", "emissivity": 0.9, "temperature": 1400.0},
            {"name": "load", "emissivity": 0.7, "temperature": np.float64(600.0)},
        ],
    }
    from_dict, _ = radiant.heat(case, frame=False)
    from_file, _ = radiant.heat(repo / "examples" / "furnace" / "furnace.toml", frame=False)
    assert from_dict["surface"] == from_file["surface"]
    for column in list(from_file)[1:]:
        assert np.array_equal(from_dict[column], from_file[column]), column


def cli_message(stderr):
    """The command's one-line error message, without its prefix."""
    line = stderr.strip().splitlines()[-1]
    assert line.startswith("radiant: error: "), stderr
    return line.removeprefix("radiant: error: ")


def test_a_malformed_obj_is_a_value_error_with_the_commands_message(cli, tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")
    code, _, err = cli("viewfactors", bad)
    assert code == 2
    with pytest.raises(ValueError) as caught:
        radiant.load_mesh(bad)
    assert str(caught.value) == cli_message(err)
    assert f"{bad}:4" in str(caught.value)


def test_a_bad_case_is_a_value_error_with_the_commands_message(cli, repo, tmp_path):
    shutil.copy(repo / "examples" / "furnace" / "furnace.obj", tmp_path)
    case = tmp_path / "case.toml"
    case.write_text('mesh = "furnace.obj"\n\n[[surface]]\nname = "nowhere"\nemissivity = 0.5\ntemperature = 300.0\n')
    code, _, err = cli("heat", case)
    assert code == 2
    with pytest.raises(ValueError) as caught:
        radiant.heat(case)
    assert str(caught.value) == cli_message(err)
    assert f"{case}:4" in str(caught.value)
