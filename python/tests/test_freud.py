"""Against freud (voro++ inside, float32), an independent peer."""

import numpy as np
import pytest

import vorocage

freud = pytest.importorskip("freud")


def neighbour_sets(query, points, n):
    sets = [set() for _ in range(n)]
    for i, j in zip(query, points):
        sets[i].add(int(j))
    return sets


# Points, not spheres: no contacts, which analyze rightly warns of.
@pytest.mark.filterwarnings("ignore:points. no two spheres")
def test_random_periodic_points_agree_with_freud():
    rng = np.random.default_rng(5)
    n = 10_000
    side = n ** (1 / 3)
    p = rng.random((n, 3)) * side - side / 2
    box = freud.box.Box.cube(side)
    v = freud.locality.Voronoi()
    v.compute((box, p))
    ours = vorocage.cells(p, box=box, areas=True)
    # Volumes to freud's float32.
    np.testing.assert_allclose(v.volumes, ours.volumes, rtol=1e-5)
    theirs = neighbour_sets(v.nlist.query_point_indices, v.nlist.point_indices, n)
    mine = [set(ours.neighbours(i).tolist()) for i in range(n)]
    # freud never has a neighbour we lack; the pairs it lacks are facets
    # whose normal voro++ returned as zero (freud skips those): few, and
    # present from both sides in ours.
    assert all(theirs[i] <= mine[i] for i in range(n))
    lacking = [(i, j) for i in range(n) for j in mine[i] - theirs[i]]
    assert len(lacking) < 0.01 * sum(len(s) for s in mine)
    assert all(i in mine[j] for i, j in lacking)
    # Q6 over the Voronoi neighbours, classic and facet-area weighted:
    # freud's Steinhardt on our neighbours and facet areas agrees on every
    # particle; on freud's own list, where it has the neighbours whole,
    # all but its float32 tail (its facet areas) do.
    a = vorocage.analyze(p, box=box, diameters=1e-3, bootstrap=0)
    query = np.repeat(np.arange(n), np.diff(ours.offsets))
    vectors = box.wrap(p[ours.indices] - p[query])
    our_list = freud.locality.NeighborList.from_arrays(
        n, n, query, ours.indices, vectors, ours.areas
    )
    whole = np.array([theirs[i] == mine[i] for i in range(n)])
    for weighted, ours_q6 in [(True, "q6_weighted"), (False, "q6")]:
        st = freud.order.Steinhardt(6, weighted=weighted)
        st.compute((box, p), neighbors=our_list)
        diff = np.abs(st.particle_order - a["spheres"][ours_q6])
        assert diff.max() < 1e-4, (ours_q6, diff.max())
        st.compute((box, p), neighbors=v.nlist)
        diff = np.abs(st.particle_order - a["spheres"][ours_q6])[whole]
        assert np.quantile(diff, 0.999) < 1e-4, (ours_q6, np.quantile(diff, 0.999))


def fcc(cells):
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    grid = np.array([[i, j, k] for i in range(cells) for j in range(cells) for k in range(cells)])
    return (grid[:, None, :] + basis[None, :, :]).reshape(-1, 3)


def test_a_perturbed_fcc_crystal():
    """Moved by up to 1e-4: every cell keeps its 12 nearest neighbours (and
    gains tiny facets of the broken degeneracy), the relation is symmetric
    and the cells fill the box. freud, on the same input, gives some cells
    9 to 11 neighbours and one-sided pairs (printed)."""
    cells = 6
    side = float(cells)
    rng = np.random.default_rng(2)
    p = fcc(cells) + rng.uniform(-1e-4, 1e-4, (4 * cells**3, 3))
    ours = vorocage.cells(p, box=side)
    counts = np.diff(ours.offsets)
    assert counts.min() >= 12
    mine = [set(ours.neighbours(i).tolist()) for i in range(len(p))]
    assert all(i in mine[j] for i in range(len(p)) for j in mine[i])
    assert ours.volumes.sum() == pytest.approx(side**3, rel=1e-12)
    v = freud.locality.Voronoi()
    v.compute((freud.box.Box.cube(side), p - side / 2))
    theirs = neighbour_sets(v.nlist.query_point_indices, v.nlist.point_indices, len(p))
    fewer = sum(len(s) < 12 for s in theirs)
    one_sided = sum(1 for i in range(len(p)) for j in theirs[i] if i not in theirs[j])
    print(f"freud on fcc perturbed by 1e-4: {fewer} cells with fewer than 12 neighbours, "
          f"{one_sided} one-sided pairs; vorocage: none")


def test_a_triclinic_box_against_freud():
    """5,000 random points in a box with all three tilts, given as a freud
    Box: freud (voro++, float32) agrees on every cell's volume to float32's
    precision and never lists a neighbour vorocage lacks."""
    rng = np.random.default_rng(5)
    n = 5000
    side = float(n) ** (1 / 3)
    box = freud.box.Box(Lx=side, Ly=side, Lz=side, xy=0.3, xz=-0.2, yz=0.25)
    p = np.asarray(box.make_absolute(rng.random((n, 3))), dtype=np.float64)
    ours = vorocage.cells(p, box=box)
    assert ours.volumes.sum() == pytest.approx(side**3, rel=1e-6)
    v = freud.locality.Voronoi()
    v.compute((box, p))
    assert np.max(np.abs(ours.volumes - v.volumes) / v.volumes) < 1e-5
    theirs = neighbour_sets(v.nlist.query_point_indices, v.nlist.point_indices, n)
    mine = [set(ours.neighbours(i).tolist()) for i in range(n)]
    assert all(theirs[i] <= mine[i] for i in range(n))
