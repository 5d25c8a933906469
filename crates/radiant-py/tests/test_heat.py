"""Heat cases from Python: energy balance, the table's forms, stopping."""

import numpy as np
import pytest
import radiant


@pytest.fixture
def furnace(repo):
    return repo / "examples" / "furnace" / "furnace.toml"


def test_the_furnace_table_is_consistent_with_its_summary(furnace):
    table, summary = radiant.heat(furnace, frame=False)
    names = table["surface"]
    q = dict(zip(names, table["heat_rate"]))
    assert q["burner"] > 0 > q["load"]
    walls = [i for i, n in enumerate(names) if n not in ("burner", "load")]
    assert np.all(table["heat_flux"][walls] == 0.0)  # adiabatic
    assert np.all((600.0 < table["temperature"][walls]) & (table["temperature"][walls] < 1400.0))
    # energy_residual = (sum Q_i - Q_open) / (sum |Q_i| + |Q_open|).
    q_open = summary["open_heat_rate"]
    residual = (sum(table["heat_rate"]) - q_open) / (sum(abs(table["heat_rate"])) + abs(q_open))
    assert residual == pytest.approx(summary["energy_residual"], rel=1e-9)
    assert np.allclose(table["heat_rate"], table["heat_flux"] * table["area"], rtol=1e-12, atol=0)


SIGMA = 5.670374419e-8  # W m^-2 K^-4 (CODATA 2018)


def test_a_two_surface_enclosure_matches_the_net_radiation_closed_form(tmp_path):
    """The unit cube's floor (T1, e1) inside its other five faces (T2, e2):
    Q = sigma (T1^4 - T2^4) / ((1 - e1)/(e1 A1) + 1/(A1 F12) + (1 - e2)/(e2 A2)),
    F12 = 1 (Howell, Menguc & Siegel, the two-surface enclosure)."""
    v = [[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)]
    faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    lines = [f"v {x} {y} {z}" for x, y, z in v] + ["g floor"]
    lines += ["f " + " ".join(str(i + 1) for i in faces[0]), "g rest"]
    lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces[1:]]
    (tmp_path / "box.obj").write_text("\n".join(lines) + "\n")
    (t1, e1), (t2, e2) = (1000.0, 0.8), (400.0, 0.3)
    case = {
        "mesh": str(tmp_path / "box.obj"),
        "surface": [
            {"name": "floor", "emissivity": e1, "temperature": t1},
            {"name": "rest", "emissivity": e2, "temperature": t2},
        ],
    }
    table, summary = radiant.heat(case, ff_method="exact", frame=False)
    a1, a2 = 1.0, 5.0
    expected = SIGMA * (t1**4 - t2**4) / ((1 - e1) / (e1 * a1) + 1 / a1 + (1 - e2) / (e2 * a2))
    q = dict(zip(table["surface"], table["heat_rate"]))
    # The exact engine's factors close to ~1e-6 (its cubature tolerance).
    assert q["floor"] == pytest.approx(expected, rel=1e-5)
    assert q["rest"] == pytest.approx(-expected, rel=1e-5)
    assert summary["termination"] == "Converged"


def test_the_table_is_a_data_frame_when_asked(furnace):
    pandas = pytest.importorskip("pandas")
    table, _ = radiant.heat(furnace, frame=True)
    assert isinstance(table, pandas.DataFrame)
    assert list(table.columns) == [
        "surface", "area", "emissivity", "temperature", "heat_flux", "heat_rate", "radiosity", "irradiance"
    ]


def test_progress_false_stops_the_solve(furnace):
    with pytest.raises(radiant.Stopped, match="interrupted"):
        radiant.heat(furnace, solver="gauss-seidel", subdivide=6, progress=lambda done, total: False)


def test_progress_counts_factor_rows(furnace):
    calls = []
    radiant.heat(furnace, subdivide=2, progress=lambda done, total: calls.append((done, total)))
    assert calls and all(0 <= done < total for done, total in calls)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"solver": "newton"}, 'solver="newton"'),
        ({"tolerance": 0.0}, "tolerance=0"),
        ({"ff_method": "magic"}, 'method="magic"'),
        ({"subdivide": 2000}, "subdivide=2000"),
    ],
)
def test_bad_options_are_value_errors(furnace, options, message):
    with pytest.raises(ValueError, match=message):
        radiant.heat(furnace, **options)


def test_a_bad_dict_case_names_the_key():
    with pytest.raises(ValueError, match="<case dict>"):
        radiant.heat({"mesh": "x.obj", "defaults": {"emissivity": float("nan")}})
    with pytest.raises(ValueError, match="<case dict>: mesh: object is not a TOML value"):
        radiant.heat({"mesh": object()})
