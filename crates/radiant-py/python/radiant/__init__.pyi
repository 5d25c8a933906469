"""Type stubs of the radiant package (view factors, radiation heat
transfer and rendering with NumPy arrays)."""

from os import PathLike
from typing import Any, Callable, Literal, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

Progress = Callable[[int, int], Optional[bool]]
"""``progress(done, total)``: called about ten times a second and once at
the end; returning False (exactly) stops the run and raises ``Stopped``
(``render`` returns the image so far instead)."""

Method = Literal[
    "exact", "analytic", "hybrid", "hemicube", "raycast", "gpu", "gpu-hw", "gpu-hw-sc", "gpu-hw-sc-pc"
]

class Stopped(Exception):
    """A run stopped before its end because its progress callback returned
    False; nothing was returned."""

class Mesh:
    """Named surfaces made of patches (planar convex polygons of 3 or 4
    vertices; larger faces are split into triangle fans)."""

    def __init__(
        self,
        vertices: npt.ArrayLike,
        faces: Union[npt.ArrayLike, Sequence[Sequence[int]]],
        groups: Optional[Sequence[Optional[str]]] = None,
    ) -> None:
        """A mesh from vertex coordinates ``(n, 3)``, faces (an ``(m, k)``
        integer array or a sequence of index sequences, counter-clockwise
        seen from the front) and optionally each face's group: faces of one
        group form one surface named by it; a face with no group (or
        ``groups=None``) is a surface ``face<k>`` of its own (k counted from
        1), the rule of OBJ files. Raises ValueError naming the face for an
        index out of range or a degenerate, non-planar or non-convex face."""
    @property
    def vertices(self) -> npt.NDArray[np.float64]:
        """The patches' corners, welded, as an ``(n, 3)`` array."""
    @property
    def faces(self) -> list[npt.NDArray[np.int64]]:
        """Each patch's indices into ``vertices`` (3 or 4 of them)."""
    @property
    def surface_names(self) -> list[str]:
        """The surfaces' names, in surface order (the order of the matrix
        rows and of the heat table)."""
    @property
    def areas(self) -> npt.NDArray[np.float64]:
        """Each surface's area (length unit squared)."""
    @property
    def patch_surfaces(self) -> npt.NDArray[np.int64]:
        """Each patch's surface index."""
    @property
    def patch_areas(self) -> npt.NDArray[np.float64]:
        """Each patch's area (length unit squared)."""
    @property
    def normals(self) -> npt.NDArray[np.float64]:
        """Each patch's unit normal on its front side, ``(m, 3)``."""
    @property
    def centroids(self) -> npt.NDArray[np.float64]:
        """Each patch's area centroid, ``(m, 3)``."""
    def __len__(self) -> int:
        """The number of patches."""

def load_mesh(path: Union[str, PathLike[str]], surfaces: Literal["groups", "faces"] = "groups") -> Mesh:
    """Reads a mesh file (OBJ): each group is a surface (``surfaces="groups"``,
    ungrouped faces are surfaces ``face<k>``) or each face is one
    (``"faces"``). Raises ValueError with the file and line of bad input."""

def builtin_mesh(name: str, surfaces: Literal["groups", "faces"] = "groups") -> Mesh:
    """A built-in geometry (``radiant viewfactors --builtin NAME``):
    geometry1, geometry2, cube, ..."""

@overload
def view_factors(
    mesh: Mesh,
    method: Optional[Method] = None,
    *,
    sparse: Literal[False] = False,
    threshold: float = 0.0,
    subdivide: int = 1,
    max_area: Optional[float] = None,
    resolution: Optional[int] = None,
    emitter_subdivide: Optional[int] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    repair: bool = False,
    progress: Optional[Progress] = None,
) -> tuple[npt.NDArray[np.float64], list[str], dict[str, Any]]: ...
@overload
def view_factors(
    mesh: Mesh,
    method: Optional[Method] = None,
    *,
    sparse: Literal[True],
    threshold: float = 0.0,
    subdivide: int = 1,
    max_area: Optional[float] = None,
    resolution: Optional[int] = None,
    emitter_subdivide: Optional[int] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    repair: bool = False,
    progress: Optional[Progress] = None,
) -> tuple[Any, list[str], dict[str, Any]]:
    """The surface view-factor matrix ``F`` (``F[i, j]``: the fraction of
    the energy leaving surface i that reaches surface j), the surface names
    and a report: ``report["stats"]`` holds the closure (row sums,
    ``closure_max_error``, ``open``, ``escaping``) and reciprocity
    (``reciprocity``, max |A_i F_ij - A_j F_ji| / max A_i F_ij) figures of
    ``radiant viewfactors --json``.

    With ``sparse=True``, ``F`` is a ``scipy.sparse.csr_matrix`` of the
    entries with ``|F| >= threshold`` (the command's ``.npz``). Options left
    None take the command's defaults; ``subdivide``/``max_area`` split the
    polygons into patches; ``repair`` enforces closure keeping reciprocity.
    Raises ValueError for bad options, MemoryError when the matrix would
    not fit, Stopped when ``progress`` returned False, KeyboardInterrupt on
    Ctrl-C."""

def heat(
    case: Union[str, PathLike[str], dict[str, Any]],
    *,
    frame: Optional[bool] = None,
    solver: Literal["auto", "direct", "gauss-seidel", "shooting"] = "auto",
    subdivide: int = 1,
    ff_method: Optional[Method] = None,
    resolution: Optional[int] = None,
    emitter_subdivide: Optional[int] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    tolerance: float = 1e-10,
    require_closed: bool = False,
    progress: Optional[Progress] = None,
) -> tuple[Any, dict[str, Any]]:
    """Solves a heat case (a TOML case file's path, or a dict with its keys,
    docs/heat-case-format.md) as ``radiant heat`` does. Returns the table of
    the command's CSV (columns surface, area, emissivity, temperature,
    heat_flux, heat_rate, radiosity, irradiance: a pandas DataFrame when
    pandas is installed or ``frame=True``, else a dict of NumPy arrays) and
    the summary of ``radiant heat --json`` (iterations, termination,
    energy_residual, closure_max_deviation, ...). Raises ValueError with the
    case's file and line for bad input."""

Integrator = Literal["path", "light", "radiosity", "pmm"]

def render(
    scene: Optional[Union[str, PathLike[str]]] = None,
    *,
    builtin: Optional[str] = None,
    integrator: Integrator = "path",
    spp: Optional[int] = None,
    time: Optional[float] = None,
    accuracy: Optional[float] = None,
    min_spp: Optional[int] = None,
    max_spp: Optional[int] = None,
    width: Optional[int] = None,
    height: Optional[int] = None,
    seed: Optional[int] = None,
    max_depth: Optional[int] = None,
    filter: Optional[Literal["box", "gaussian"]] = None,
    default_light: bool = True,
    stop: Optional[float] = None,
    patch_size: Optional[float] = None,
    elements: Optional[int] = None,
    prr_stop: Optional[str] = None,
    prr_final: Optional[float] = None,
    source_threshold: Optional[float] = None,
    photons: Optional[int] = None,
    neighbours: Optional[int] = None,
    low_frequency: bool = True,
    defines: Optional[Sequence[tuple[str, str]]] = None,
    strict: bool = False,
    progress: Optional[Progress] = None,
) -> tuple[npt.NDArray[np.float32], dict[str, npt.NDArray[np.float32]], dict[str, Any]]:
    """Renders a scene as ``radiant render`` does: ``scene`` is the path of
    any file the command reads (TOML, Mitsuba XML, OBJ, glTF, PLY, STL,
    serialized; loader warnings become UserWarnings) or ``builtin`` a
    built-in's name (default: the Cornell box).

    Returns ``(image, layers, summary)``: the developed linear radiance as
    an ``(H, W, 3)`` float32 array, bit-identical to the command's EXR or
    ``.npy`` output for the same inputs; the film's layers by name (each
    ``(H, W, 3)`` float32; a pmm render's components); and a summary dict
    (integrator, width, height, spp, samples, seconds, samples_per_s,
    threads, mean_rgb, stopped).

    Keywords left None take the command's defaults (``radiant render
    --help``): ``spp`` (the scene file's, else 64), or ``time`` (seconds),
    or ``accuracy`` with ``min_spp``/``max_spp``; ``max_depth`` (65, pmm
    16); ``default_light=False`` is ``--no-default-light``; ``stop``,
    ``patch_size``, ``elements`` are the radiosity pre-pass's; ``prr_stop``
    ... ``low_frequency`` the pmm method's; ``defines``/``strict`` a
    Mitsuba file's ``-D``/``--strict``. ``progress(done, total)`` gets the
    thousandths of the pass under way; returning False stops the render at
    its next wave and returns the image so far (``summary["stopped"]``,
    unlike the other functions, which raise Stopped). Raises ValueError
    with the command's message for bad input (file and line for a
    malformed scene), MemoryError for an image that would not fit,
    KeyboardInterrupt on Ctrl-C."""
