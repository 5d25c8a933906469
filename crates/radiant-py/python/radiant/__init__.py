"""radiant from Python: view factors, radiation heat transfer and rendering with NumPy.

The engines are radiant's own (Rust), called the way the ``radiant`` command
calls them, so the arrays are bit-identical to the command's outputs for the
same inputs. The GIL is released while Rust works; Ctrl-C stops a run at its
next consistent point and raises ``KeyboardInterrupt``.

    >>> import radiant
    >>> mesh = radiant.builtin_mesh("cube")
    >>> F, names, report = radiant.view_factors(mesh)
    >>> table, summary = radiant.heat("examples/furnace/furnace.toml")
    >>> image, layers, summary = radiant.render(builtin="cornell-box", spp=16)

Errors are Python exceptions with the command line's messages: ``ValueError``
for bad input (naming the file and line), ``MemoryError`` for a dense matrix
that would not fit, ``radiant.Stopped`` when a progress callback returned
False.
"""

from . import _radiant
from ._radiant import Mesh, Stopped, builtin_mesh, load_mesh, render

__all__ = ["Mesh", "Stopped", "builtin_mesh", "heat", "load_mesh", "render", "view_factors"]
__version__ = _radiant.__version__


def view_factors(mesh, method=None, *, sparse=False, threshold=0.0, **options):
    """The surface view-factor matrix of ``mesh``.

    Returns ``(F, names, report)``: ``F[i, j]`` is the fraction of the
    energy leaving surface ``names[i]`` that reaches surface ``names[j]``
    (an (s, s) float64 array, or a ``scipy.sparse.csr_matrix`` with
    ``sparse=True``, keeping the entries with ``|F| >= threshold`` as the
    command's ``.npz`` output does), and ``report`` a dict with the closure
    and reciprocity statistics (``report["stats"]``), the engine and time.

    ``method`` and ``options`` are the command's (``radiant viewfactors
    --help``; None: its default, the accurate engine): ``subdivide``, ``max_area``, ``resolution``,
    ``emitter_subdivide``, ``samples``, ``seed``, ``repair``, and
    ``progress``, a callable ``progress(done_rows, total_rows)`` called
    about ten times a second that may return False to stop (then
    ``radiant.Stopped`` is raised).
    """
    if not (threshold >= 0.0 and threshold != float("inf")):
        raise ValueError(f"threshold={threshold}: give a non-negative number")
    F, names, report = _radiant.view_factors(mesh, method, **options)
    if sparse:
        F = _csr(F, threshold)
    return F, names, report


def _csr(F, threshold):
    """The kept entries of ``F`` as CSR: those that are not zero and whose
    magnitude is at least ``threshold`` (radiant.io's .npz rule)."""
    import numpy as np
    from scipy.sparse import csr_matrix

    kept = (F != 0.0) & ~(np.abs(F) < threshold)
    rows, cols = np.nonzero(kept)
    return csr_matrix((F[rows, cols], (rows, cols)), shape=F.shape)


def heat(case, *, frame=None, **options):
    """Solves a heat case: ``case`` is the path of a case file (TOML, see
    docs/heat-case-format.md) or a dict with its keys (a relative mesh path
    is then relative to the working directory).

    Returns ``(table, summary)``: ``table`` has the columns of the command's
    CSV output (``surface``, ``area``, ``emissivity``, ``temperature``,
    ``heat_flux``, ``heat_rate``, ``radiosity``, ``irradiance``), as a
    pandas DataFrame when pandas is installed (``frame=None``) or asked for
    (``frame=True``), else a dict of NumPy arrays (names: a list);
    ``summary`` is the dict of ``radiant heat --json``.

    ``options`` are the command's (``radiant heat --help``): ``solver``
    ("auto": direct up to 4096 nodes, else "gauss-seidel"; "shooting"),
    ``subdivide``, ``ff_method``,
    ``resolution``, ``emitter_subdivide``, ``samples``, ``seed``,
    ``tolerance``, ``require_closed``, and ``progress``, a callable
    ``progress(done_rows, total_rows)`` that may return False to stop (then
    ``radiant.Stopped`` is raised).
    """
    table, summary = _radiant.heat(case, **options)
    if frame is None:
        try:
            import pandas  # noqa: F401
        except ImportError:
            frame = False
        else:
            frame = True
    if frame:
        import pandas

        table = pandas.DataFrame(table)
    return table, summary
