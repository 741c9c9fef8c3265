"""vorocage from Python: exact Voronoi cells, packing analysis and cluster
ensembles of sphere packings, with numpy arrays in and out.

The work runs in the Rust library without the GIL, on ``threads`` threads
(all cores by default); results do not depend on the thread count. Arrays
are copied only when they are not C-contiguous float64; bad input raises
``TypeError`` (dtype, shape) or ``ValueError`` (values, naming the index).
"""

import json as _json
import numbers as _numbers

import numpy as _np

from . import _vorocage

__version__ = _vorocage.__version__
__all__ = ["Cells", "cells", "analyze", "ensemble", "cluster", "packing", "verify"]


def _count(name, value, least=0, bits=64):
    """An integer argument checked as the CLI checks its flag: None, or an
    integer from ``least`` to 2**bits - 1 (ValueError naming it otherwise)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, _numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if not least <= value < 2**bits:
        raise ValueError(f"{name} must be an integer from {least} to {2**bits - 1}, got {value}")
    return value


def _points(points, dims=(2, 3)):
    arr = _np.asarray(points)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"points must be an array of numbers, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] not in dims:
        want = " or ".join(f"(n, {d})" for d in dims)
        raise TypeError(f"points must have shape {want}, got {arr.shape}")
    arr = _np.ascontiguousarray(arr, dtype=_np.float64)
    finite = _np.isfinite(arr).all(axis=1)
    if not finite.all():
        i = int(_np.flatnonzero(~finite)[0])
        raise ValueError(f"point {i} has a NaN or infinite coordinate: {arr[i].tolist()}")
    return arr


def _box(box, dim=3):
    """None, a side, ``dim`` sides, a dim x dim upper triangular matrix whose
    columns are the box vectors, or a freud Box. A tilted box comes back as
    its sides and then its tilts as LAMMPS gives them: (Lx, Ly, xy) in 2D,
    (Lx, Ly, Lz, xy, xz, yz) in 3D (lengths: freud's tilt factors times Ly
    or Lz)."""
    if box is None:
        return None
    if isinstance(box, (str, bytes)):
        raise TypeError(f"box must be a side, {dim} sides, a {dim} x {dim} matrix or a freud Box, got {box!r}")
    tilts = (0.0,) * (dim * (dim - 1) // 2)
    if hasattr(box, "Lx"):
        if bool(getattr(box, "is2D", False)) != (dim == 2):
            raise ValueError(f"a {'2D' if dim == 3 else '3D'} box for {dim}D points")
        xy, xz, yz = (float(getattr(box, t, 0.0)) for t in ("xy", "xz", "yz"))
        ly, lz = float(box.Ly), float(box.Lz)
        tilts = (xy * ly,) if dim == 2 else (xy * ly, xz * lz, yz * lz)
        box = (float(box.Lx), ly, lz)[:dim]
    arr = _np.asarray(box, dtype=_np.float64)
    if arr.ndim == 0:
        sides = (float(arr),) * dim
    elif arr.shape == (dim,):
        sides = tuple(float(x) for x in arr)
    elif arr.shape == (dim, dim):
        if _np.count_nonzero(_np.tril(arr, -1)):
            raise ValueError("a box matrix must be upper triangular (LAMMPS's restricted triclinic form)")
        sides = tuple(float(x) for x in _np.diag(arr))
        tilts = (float(arr[0, 1]),) if dim == 2 else (float(arr[0, 1]), float(arr[0, 2]), float(arr[1, 2]))
    else:
        raise TypeError(
            f"box must be a side, {dim} sides or a {dim} x {dim} matrix, got shape {arr.shape}"
        )
    if not all(_np.isfinite(s) and s > 0 for s in sides):
        raise ValueError(f"box sides must be finite and positive, got {sides}")
    if not all(_np.isfinite(t) for t in tilts):
        raise ValueError(f"the box's tilts must be finite, got {tilts}")
    if not any(tilts):
        return sides
    return sides + tilts


class Cells:
    """Voronoi cells of n points.

    ``volumes``: float64 (n,), NaN where the cell is unbounded (2D: areas);
    ``offsets`` (n + 1,) and ``indices``: the neighbours of point i are
    ``indices[offsets[i]:offsets[i + 1]]``; ``areas``: the facet areas (2D:
    edge lengths) in the order of ``indices``, when asked for.
    """

    def __init__(self, raw, neighbours, areas):
        self.volumes = raw["volumes"]
        self.offsets = raw["offsets"] if neighbours else None
        self.indices = raw["indices"] if neighbours else None
        self.areas = raw.get("areas") if areas else None

    def __len__(self):
        return len(self.volumes)

    @property
    def bounded(self):
        """Whether each cell is bounded."""
        return _np.isfinite(self.volumes)

    def neighbours(self, i):
        """The neighbours of point i."""
        return self.indices[self.offsets[i] : self.offsets[i + 1]]

    def __repr__(self):
        return f"Cells({len(self)} cells, {int(self.bounded.sum())} bounded)"


def cells(points, box=None, radii=None, neighbours=True, areas=False, threads=None):
    """Exact Voronoi cells of ``points`` (n x 3, or n x 2 for disks) in open
    space or the periodic box ``box``; with ``radii`` (n, for spheres) their
    Laguerre (power) cells, in open space or a periodic box (tilted too): a
    sphere whose power cell is empty has volume 0 and no neighbours. Equal
    radii give the Voronoi cells exactly."""
    p = _points(points)
    threads = _count("threads", threads, 1)
    if radii is None:
        raw = _vorocage.cells(p, _box(box, p.shape[1]), areas, threads)
    else:
        r = _np.asarray(radii, dtype=_np.float64).ravel()
        raw = _vorocage.cells(p, _box(box, p.shape[1]), areas, threads, list(r))
    return Cells(raw, neighbours, areas)


def _spheres(columns):
    out = {}
    for name, values in columns.items():
        if name in ("rattler", "locally_jammed", "excluded"):
            out[name] = _np.array(values, dtype=bool)
        elif name in ("index", "contacts"):
            out[name] = _np.array(values, dtype=_np.int64)
        else:
            out[name] = _np.array([_np.nan if v is None else v for v in values], dtype=_np.float64)
    return out


def analyze(points, box=None, diameters=None, contact_tol=None, margin=None, soft=False,
            bootstrap=None, threads=None, cells=None):
    """``vorocage analyze`` on sphere centres ``points`` (n x 3): a dict with
    ``summary`` (the fields of the CLI's JSON) and ``spheres`` (per-sphere
    arrays: diameter, volume, phi_local, contacts, voronoi_neighbours, q4, q6,
    q4_weighted, q6_weighted, rattler, locally_jammed, excluded, and the cell
    shapes beta_surface, beta_volume, surface_eigenvalue_1..3 and
    volume_eigenvalue_1..3: docs/cell-shape.md). Without a
    box the sample is finite and spheres within ``margin`` diameters of its
    edge are left out; overlaps count as contacts and warn unless ``soft``.
    ``diameters`` (required, as the CLI requires them of a file without
    them): one number for all spheres or one per sphere; unequal ones are
    analysed on Laguerre cells unless ``cells="voronoi"``. Options left None
    take the CLI's defaults."""
    p = _points(points, dims=(3,))
    if diameters is None:
        raise ValueError("analyze needs the spheres' diameters: diameters= one number for all, or one per sphere")
    bootstrap = _count("bootstrap", bootstrap, 0, 32)
    threads = _count("threads", threads, 1)
    ds = _np.asarray(diameters, dtype=_np.float64).ravel()
    if ds.size == 1:
        ds = _np.full(len(p), ds[0])
    if ds.size != len(p):
        raise ValueError(f"{ds.size} diameters for {len(p)} points: give one or one per point")
    result = _json.loads(
        _vorocage.analyze(p, ds.tolist(), _box(box), cells, contact_tol, margin,
                          soft, bootstrap, threads)
    )
    result["spheres"] = _spheres(result["spheres"])
    return result


def ensemble(method, dim=3, clusters=None, seed=None, shells=None, threads=None,
             bootstrap=None, **method_options):
    """A cluster ensemble as ``vorocage ensemble --method METHOD`` grows it (no
    log): the result dict of its JSON. ``method_options``: ``protocol`` (mcm),
    ``drops`` (droproll), ``contact_tol`` (mcm). Ctrl-C stops it between
    clusters."""
    allowed = {"protocol", "drops", "contact_tol"}
    unknown = set(method_options) - allowed
    if unknown:
        raise TypeError(f"unknown method options {sorted(unknown)}; known: {sorted(allowed)}")
    text = _vorocage.ensemble(
        method, _count("dim", dim, 0), _count("clusters", clusters, 1), _count("seed", seed),
        _count("shells", shells, 1, 32), _count("threads", threads, 1),
        _count("bootstrap", bootstrap, 0, 32), method_options.get("protocol"),
        _count("drops", method_options.get("drops"), 1, 32), method_options.get("contact_tol"),
    )
    return _json.loads(text)


def cluster(method, seed=None, index=0, dim=3, shells=None):
    """Cluster ``index`` of the ensemble of ``method`` and ``seed``: a dict of
    ``centres`` (n x dim) and ``shells`` (each sphere's shell; -1 beyond)."""
    return _vorocage.cluster(method, _count("seed", seed), _count("index", index),
                             _count("dim", dim, 0), _count("shells", shells, 1, 32))


def packing(n=None, seed=None, threads=None, bidisperse=None, lognormal=None, diameters=None):
    """A dense random packing of ``n`` spheres in a periodic cube by the
    modified mechanical contraction method, as ``vorocage packing`` makes
    it: a dict with ``positions`` (n x 3 array), ``box`` (three sides),
    ``diameter``, ``phi`` and the rest of the CLI's ``packing`` JSON.
    Unequal spheres: ``bidisperse=(ratio, fraction)``, ``lognormal=sigma``
    or ``diameters`` (one per sphere, n is their count); then ``diameters``
    is an array of each sphere's diameter."""
    if diameters is not None:
        diameters = _np.asarray(diameters, dtype=_np.float64).ravel()
        n = len(diameters)
        diameters = diameters.tolist()
    n, seed, threads = _count("n", n, 0), _count("seed", seed), _count("threads", threads, 1)
    result = _json.loads(_vorocage.packing(n, seed, threads, bidisperse, lognormal, diameters))
    result["positions"] = _np.array(result["positions"], dtype=_np.float64)
    if "diameters" in result:
        result["diameters"] = _np.array(result["diameters"], dtype=_np.float64)
    result["box"] = (result["side"],) * 3
    return result


def verify():
    """The built-in self-checks of ``vorocage verify``: a list of dicts
    (name, passed, figure)."""
    return [
        {"name": name, "passed": passed, "figure": figure}
        for name, passed, figure in _vorocage.verify()
    ]
