"""Meshes from arrays and files, and the errors bad ones give."""

import numpy as np
import pytest
import radiant
from conftest import unit_square, write_obj


def test_a_loaded_obj_has_its_groups_areas_and_normals(plates_obj):
    mesh = radiant.load_mesh(plates_obj)
    assert mesh.surface_names == ["bottom", "top"]
    assert np.array_equal(mesh.areas, [1.0, 1.0])
    assert np.array_equal(mesh.normals, [[0, 0, 1], [0, 0, -1]])
    assert len(mesh) == 2 and mesh.vertices.shape == (8, 3)
    assert [f.tolist() for f in mesh.faces] == [[0, 1, 2, 3], [4, 5, 6, 7]]
    by_face = radiant.load_mesh(plates_obj, surfaces="faces")
    assert by_face.surface_names == ["face1", "face2"]


def test_faces_of_one_group_are_one_surface_and_ungrouped_faces_their_own():
    corners = np.vstack([unit_square(0.0, True), unit_square(1.0, False), unit_square(2.0, True)])
    faces = np.arange(12).reshape(3, 4)
    mesh = radiant.Mesh(corners, faces, groups=["a", None, "a"])
    assert mesh.surface_names == ["a", "face2"]
    assert np.array_equal(mesh.patch_surfaces, [0, 1, 0])
    assert np.array_equal(mesh.areas, [2.0, 1.0])


def test_ragged_faces_and_integer_vertices_are_accepted():
    vertices = [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 3, 0]]
    mesh = radiant.Mesh(vertices, [[0, 1, 2, 3], [3, 2, 4]])
    assert mesh.surface_names == ["face1", "face2"]
    assert mesh.areas == pytest.approx([4.0, 1.0])


@pytest.mark.parametrize(
    ("vertices", "faces", "groups", "message"),
    [
        (np.zeros((4, 2)), [[0, 1, 2]], None, r"vertices: shape \[4, 2\]; give \(n, 3\)"),
        (unit_square(0.0, True), [[0, 1, 9]], None, r"faces\[0\]: vertex index 9 is out of range"),
        (unit_square(0.0, True), [[0, 1, -1]], None, r"faces\[0\]: vertex index -1 is out of range"),
        (np.zeros((4, 3)), [[0, 1, 2]], None, r"faces\[0\]: surface \"face1\""),
        (unit_square(0.0, True), [[0, 1, 2, 3]], ["a", "b"], "groups: 2 names for 1 faces"),
        (unit_square(0.0, True), [], None, "faces: the mesh has no polygons"),
        ([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], [[0, 1, 2]], None, r"faces\[0\]"),
    ],
)
def test_bad_arrays_are_value_errors_naming_the_face(vertices, faces, groups, message):
    with pytest.raises(ValueError, match=message):
        radiant.Mesh(vertices, faces, groups)


def test_a_non_planar_face_is_split_with_a_warning(tmp_path):
    warped = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0.5], [0, 1, 0]], dtype=float)
    with pytest.warns(UserWarning, match=r"not planar .*faces\[0\]"):
        mesh = radiant.Mesh(warped, [[0, 1, 2, 3]])
    assert len(mesh.patch_areas) == 2 and len(mesh.surface_names) == 1
    # Two triangles of the quad's own vertices, split along one diagonal.
    a, b, c, d = warped
    area = lambda p, q, r: 0.5 * np.linalg.norm(np.cross(q - p, r - p))
    by_diagonal = [area(a, b, c) + area(a, c, d), area(a, b, d) + area(b, c, d)]
    assert np.isclose(by_diagonal, mesh.areas[0], rtol=1e-12).any(), (by_diagonal, mesh.areas)


def test_a_missing_file_and_an_unknown_builtin_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="nothing.obj"):
        radiant.load_mesh(tmp_path / "nothing.obj")
    with pytest.raises(ValueError, match="nonsense"):
        radiant.builtin_mesh("nonsense")
    with pytest.raises(ValueError, match='surfaces="walls"'):
        radiant.load_mesh(write_obj(tmp_path / "a.obj", {"a": [unit_square(0, True)]}), surfaces="walls")
