"""View factors from Python against closed forms and against the command."""

import math
import threading

import numpy as np
import pytest
import radiant
from conftest import unit_square


def opposed_rectangles(a, b, c):
    """F between directly opposed parallel a x b rectangles c apart
    (Howell's catalogue, C-11)."""
    x, y = a / c, b / c
    sx, sy = math.sqrt(1 + x * x), math.sqrt(1 + y * y)
    return (2 / (math.pi * x * y)) * (
        math.log(sx * sy / math.sqrt(1 + x * x + y * y))
        + x * sy * math.atan(x / sy)
        + y * sx * math.atan(y / sx)
        - x * math.atan(x)
        - y * math.atan(y)
    )


def perpendicular_rectangles(h, w, l):
    """F from a rectangle w x l to a perpendicular h x l one sharing the
    edge of length l (Howell's catalogue, C-14)."""
    H, W = h / l, w / l
    r = math.sqrt(H * H + W * W)
    log_term = math.log(
        (1 + W * W) * (1 + H * H) / (1 + W * W + H * H)
        * (W * W * (1 + W * W + H * H) / ((1 + W * W) * (W * W + H * H))) ** (W * W)
        * (H * H * (1 + H * H + W * W) / ((1 + H * H) * (H * H + W * W))) ** (H * H)
    )
    return (W * math.atan(1 / W) + H * math.atan(1 / H) - r * math.atan(1 / r) + log_term / 4) / (math.pi * W)


def cube_arrays():
    """The unit cube as 8 vertices and 6 inward-facing quads, one group each."""
    v = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=float)
    faces = np.array(
        [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]], dtype=np.int32
    )
    return v, faces, ["bottom", "top", "front", "back", "left", "right"]


# The exact engine's quadrature is adaptive to an absolute 1e-6 per pair
# (ExactOptions::default().tolerance); the closed forms are checked to it.
EXACT_TOLERANCE = 1e-6


def test_opposed_squares_match_the_closed_form():
    corners = np.vstack([unit_square(0.0, True), unit_square(1.0, False)])
    mesh = radiant.Mesh(corners, [[0, 1, 2, 3], [4, 5, 6, 7]], groups=["bottom", "top"])
    F, names, report = radiant.view_factors(mesh)
    assert names == ["bottom", "top"]
    expected = opposed_rectangles(1, 1, 1)
    assert F[0, 1] == pytest.approx(expected, abs=EXACT_TOLERANCE)
    assert F[1, 0] == pytest.approx(expected, abs=EXACT_TOLERANCE)
    assert F[0, 0] == 0.0 and F[1, 1] == 0.0
    assert report["stats"]["open"] is True
    assert report["stats"]["reciprocity"] < 1e-12


def test_cube_from_arrays_is_closed_with_the_closed_form_factors():
    v, faces, groups = cube_arrays()
    mesh = radiant.Mesh(v, faces, groups)
    assert mesh.surface_names == groups
    assert np.allclose(mesh.areas, 1.0)
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    # Inward normals: every patch faces the cube's centre.
    assert np.all(np.einsum("ij,ij->i", mesh.normals, 0.5 - mesh.centroids) > 0)
    F, names, report = radiant.view_factors(mesh)
    opposite, adjacent = opposed_rectangles(1, 1, 1), perpendicular_rectangles(1, 1, 1)
    pairs = {(0, 1), (2, 3), (4, 5)}
    for i in range(6):
        for j in range(6):
            if i == j:
                assert F[i, j] == 0.0
            elif (min(i, j), max(i, j)) in pairs:
                assert F[i, j] == pytest.approx(opposite, abs=EXACT_TOLERANCE)
            else:
                assert F[i, j] == pytest.approx(adjacent, abs=EXACT_TOLERANCE)
    assert np.allclose(F.sum(axis=1), 1.0, rtol=0, atol=6 * EXACT_TOLERANCE)
    assert report["stats"]["closure_max_error"] < 6 * EXACT_TOLERANCE


def test_the_same_mesh_from_arrays_and_from_the_builtin_gives_the_same_factors():
    v, faces, _ = cube_arrays()
    from_arrays = radiant.view_factors(radiant.Mesh(v, faces, None), subdivide=2)[0]
    builtin = radiant.view_factors(radiant.builtin_mesh("cube", surfaces="faces"), subdivide=2)[0]
    # Same factors, though the two cubes order and orient their faces
    # differently: compare the sorted rows' sorted entries.
    def canonical(F):
        return np.array(sorted(map(tuple, np.sort(F, axis=1))))

    assert np.allclose(canonical(from_arrays), canonical(builtin), rtol=0, atol=1e-12)


def test_the_matrix_is_a_plain_array_handed_over_without_a_copy():
    F, _, _ = radiant.view_factors(radiant.builtin_mesh("cube"))
    assert F.dtype == np.float64 and F.shape == (6, 6)
    assert F.flags["C_CONTIGUOUS"] and F.flags["WRITEABLE"]
    # The memory belongs to the Rust vector numpy was given, not to numpy.
    assert not F.flags["OWNDATA"]


def test_progress_sees_every_row_and_false_stops():
    calls = []
    mesh = radiant.builtin_mesh("cube")
    radiant.view_factors(mesh, subdivide=3, progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (54, 54)
    assert all(total == 54 and 0 <= done <= total for done, total in calls)
    # Large enough (1536 patches, seconds of work) that the first call back,
    # after 0.1 s, comes before the end on any machine.
    with pytest.raises(radiant.Stopped, match="interrupted: view factors stopped after"):
        radiant.view_factors(mesh, subdivide=16, progress=lambda done, total: False)


def test_an_exception_in_the_callback_stops_the_run_and_propagates():
    def boom(done, total):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        radiant.view_factors(radiant.builtin_mesh("cube"), subdivide=6, progress=boom)


def test_the_gil_is_released_while_rust_works():
    mesh = radiant.builtin_mesh("cube")
    result = {}
    worker = threading.Thread(target=lambda: result.update(F=radiant.view_factors(mesh, subdivide=8)[0]))
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        worker.join(0.001)
    assert "F" in result
    # Had the call held the GIL, this thread could not have run during it.
    assert ticks > 1


def test_sparse_keeps_the_entries_at_or_above_the_threshold():
    scipy_sparse = pytest.importorskip("scipy.sparse")
    mesh = radiant.builtin_mesh("cube", surfaces="faces")
    dense, names, _ = radiant.view_factors(mesh, subdivide=2)
    threshold = 0.2
    sparse, names_sparse, _ = radiant.view_factors(mesh, subdivide=2, sparse=True, threshold=threshold)
    assert isinstance(sparse, scipy_sparse.csr_matrix) and names_sparse == names
    kept = np.where(np.abs(dense) >= threshold, dense, 0.0)
    assert np.array_equal(sparse.toarray(), kept)
    assert sparse.nnz == np.count_nonzero(kept)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"method": "nonsense"}, "method=\"nonsense\": give one of"),
        ({"subdivide": 0}, "subdivide=0: give a number from 1 to 1000"),
        ({"max_area": -1.0}, "max_area=-1: give a positive area"),
        ({"resolution": 3, "method": "hemicube"}, "resolution=3"),
        ({"samples": 0, "method": "raycast"}, "samples=0"),
        ({"threshold": -1.0, "sparse": True}, "threshold=-1.0"),
    ],
)
def test_bad_options_are_value_errors(options, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        radiant.view_factors(radiant.builtin_mesh("cube"), **options)


def test_a_dense_matrix_that_would_not_fit_is_a_memory_error(monkeypatch):
    monkeypatch.setenv("RADIANT_MEMORY_LIMIT", "1K")
    mesh = radiant.builtin_mesh("geometry2", surfaces="faces")
    with pytest.raises(MemoryError, match="more than the limit"):
        radiant.view_factors(mesh)


def test_ctrl_c_stops_the_run_with_keyboard_interrupt():
    import os
    import signal

    seen = []

    def interrupt_once(done, total):
        seen.append((done, total))
        if len(seen) == 1:
            os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C in a terminal

    with pytest.raises(KeyboardInterrupt):
        radiant.view_factors(radiant.builtin_mesh("cube"), subdivide=12, progress=interrupt_once)
    # Stopped early: the run did not reach its last row.
    assert seen and seen[-1][0] < seen[-1][1] == 864
