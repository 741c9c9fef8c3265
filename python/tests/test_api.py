"""The package's functions: results equal to the CLI's, shapes, errors."""

import json
import subprocess
import warnings

import numpy as np
import pytest

import vorocage


def dumps(value):
    return json.dumps(value, sort_keys=True)


def test_analyze_equals_the_cli(tmp_path, vorocage_bin):
    p = vorocage.packing(200, seed=3)
    side, d = p["side"], p["diameter"]
    rng = np.random.default_rng(0)
    # A little noise so that the spheres overlap: warned about, as by the CLI.
    points = p["positions"] + rng.uniform(-1e-3, 1e-3, p["positions"].shape)
    np.savetxt(tmp_path / "p.txt", points, fmt="%.17g")
    subprocess.run(
        [vorocage_bin, "analyze", "p.txt", "--box", repr(side), "--diameter", repr(d),
         "--out", "a.json"],
        cwd=tmp_path, check=True, capture_output=True,
    )
    cli = json.loads((tmp_path / "a.json").read_text())
    with pytest.warns(UserWarning, match="pairs overlap"):
        ours = vorocage.analyze(points, box=side, diameters=d)
    assert dumps(ours["summary"]) == dumps(cli["summary"])
    for name, values in cli["spheres"].items():
        expected = np.array([np.nan if v is None else v for v in values], dtype=np.float64)
        np.testing.assert_array_equal(ours["spheres"][name].astype(np.float64), expected)


def test_a_bidisperse_packing_equals_the_cli(tmp_path, vorocage_bin):
    subprocess.run(
        [vorocage_bin, "packing", "--n", "100", "--seed", "2", "--bidisperse", "1.4:0.5",
         "--out", "b.json"],
        cwd=tmp_path, check=True, capture_output=True,
    )
    cli = json.loads((tmp_path / "b.json").read_text())["packing"]
    p = vorocage.packing(100, seed=2, bidisperse=(1.4, 0.5))
    np.testing.assert_array_equal(p["positions"], np.array(cli["positions"]))
    np.testing.assert_array_equal(p["diameters"], np.array(cli["diameters"]))
    same = vorocage.packing(seed=2, diameters=[1.4] * 50 + [1.0] * 50)
    np.testing.assert_array_equal(same["positions"], p["positions"])
    subprocess.run(
        [vorocage_bin, "analyze", "b.json", "--out", "a.json"],
        cwd=tmp_path, check=True, capture_output=True,
    )
    expected = json.loads((tmp_path / "a.json").read_text())["summary"]
    ours = vorocage.analyze(p["positions"], box=p["box"], diameters=p["diameters"])
    assert dumps(ours["summary"]) == dumps(expected)
    assert ours["summary"]["cells"] == "laguerre"
    assert ours["summary"]["all"]["phi_ratio"]["mean"] == pytest.approx(p["phi"], rel=1e-12)
    np.testing.assert_array_equal(ours["spheres"]["diameter"], p["diameters"])
    voronoi = vorocage.analyze(p["positions"], box=p["box"], diameters=p["diameters"],
                               cells="voronoi")
    assert voronoi["summary"]["cells"] == "voronoi"
    with pytest.raises(ValueError, match="voronoi"):
        vorocage.analyze(p["positions"], box=p["box"], diameters=p["diameters"], cells="power")
    with pytest.raises(ValueError, match="at most one"):
        vorocage.packing(100, bidisperse=(1.4, 0.5), lognormal=0.2)
    with pytest.raises(ValueError, match="ratio"):
        vorocage.packing(100, bidisperse=(0.5, 0.5))


def test_analyze_in_a_tilted_box_equals_the_cli(tmp_path, vorocage_bin):
    p = vorocage.packing(150, seed=5)
    side = p["side"]
    # The same lattice of images, described with a tilt of a whole side.
    box = np.array([[side, side, 0.0], [0.0, side, -side], [0.0, 0.0, side]])
    np.savetxt(tmp_path / "p.txt", p["positions"], fmt="%.17g")
    subprocess.run(
        [vorocage_bin, "analyze", "p.txt", "--box", repr(side), "--tilt", repr(side), "0",
         repr(-side), "--diameter", repr(p["diameter"]), "--out", "a.json"],
        cwd=tmp_path, check=True, capture_output=True,
    )
    cli = json.loads((tmp_path / "a.json").read_text())
    ours = vorocage.analyze(p["positions"], box=box, diameters=p["diameter"])
    assert dumps(ours["summary"]) == dumps(cli["summary"])
    plain = vorocage.analyze(p["positions"], box=side, diameters=p["diameter"])
    assert ours["summary"]["phi_global"] == pytest.approx(plain["summary"]["phi_global"], rel=1e-12)
    np.testing.assert_allclose(ours["spheres"]["volume"], plain["spheres"]["volume"], rtol=1e-12)
    np.testing.assert_array_equal(ours["spheres"]["contacts"], plain["spheres"]["contacts"])


def test_ensemble_equals_the_cli(tmp_path, vorocage_bin):
    subprocess.run(
        [vorocage_bin, "ensemble", "--method", "park", "--clusters", "40", "--seed", "7",
         "--out", "e.json"],
        cwd=tmp_path, check=True, capture_output=True,
    )
    cli = json.loads((tmp_path / "e.json").read_text())
    ours = vorocage.ensemble("park", clusters=40, seed=7, threads=1)
    assert dumps(ours) == dumps(cli)
    assert dumps(vorocage.ensemble("park", clusters=40, seed=7, threads=2)) == dumps(cli)


def test_cells_in_2d_and_3d():
    grid = np.array([[x, y] for x in range(5) for y in range(5)], dtype=np.float64)
    c = vorocage.cells(grid, areas=True)
    centre = 12
    assert c.volumes[centre] == pytest.approx(1.0, abs=1e-14)
    assert sorted(c.neighbours(centre)) == [7, 11, 13, 17]
    assert np.isnan(c.volumes[0]) and not c.bounded[0]
    periodic_2d = vorocage.cells(grid, box=5.0)
    np.testing.assert_allclose(periodic_2d.volumes, 1.0, atol=1e-14)
    assert vorocage.cells(np.random.default_rng(3).random((50, 2)) * [2, 3], box=[2, 3]).volumes.sum() == pytest.approx(6.0, rel=1e-12)
    rng = np.random.default_rng(4)
    p = rng.random((500, 3)) * 5
    periodic = vorocage.cells(p, box=5.0, areas=True)
    assert periodic.volumes.sum() == pytest.approx(125.0, rel=1e-12)
    assert len(periodic.areas) == len(periodic.indices)
    # The same box given three ways, and Fortran-ordered or integer input.
    for box in ([5, 5, 5], np.diag([5.0, 5.0, 5.0])):
        np.testing.assert_array_equal(vorocage.cells(p, box=box).volumes, periodic.volumes)
    # A triclinic box (columns: the box vectors): its cells fill it.
    skew = np.array([[5.0, 1.0, -0.5], [0.0, 5.0, 0.8], [0.0, 0.0, 5.0]])
    assert vorocage.cells(p, box=skew).volumes.sum() == pytest.approx(125.0, rel=1e-12)
    # A parallelogram: the square grid in the box spanned by (4, 0) and (1, 4).
    sheared = vorocage.cells(np.array([[i, j] for j in range(4) for i in range(4)], float),
                             box=[[4.0, 1.0], [0.0, 4.0]])
    np.testing.assert_allclose(sheared.volumes, 1.0, rtol=1e-14)
    assert sheared.neighbours(0).tolist() == [1, 4, 3, 13]
    np.testing.assert_array_equal(vorocage.cells(np.asfortranarray(p), box=5).volumes,
                                  periodic.volumes)
    assert vorocage.cells(np.arange(30).reshape(10, 3) ** 1.5 % 7).volumes.shape == (10,)


def test_cluster_packing_and_verify():
    c = vorocage.cluster("cage", seed=1, index=0)
    assert c["centres"].shape[1] == 3 and c["shells"][0] == 0
    assert set(np.unique(c["shells"])) <= {-1, 0, 1, 2, 3}
    two = vorocage.cluster("park", dim=2)
    assert two["centres"].shape[1] == 2
    p = vorocage.packing(64, seed=2)
    assert p["positions"].shape == (64, 3) and 0.5 < p["phi"] < 0.7
    assert all(check["passed"] for check in vorocage.verify())


def test_bad_input_raises_the_right_error():
    good = np.random.default_rng(1).random((20, 3))
    with pytest.raises(TypeError, match=r"shape \(n, 2\) or \(n, 3\)"):
        vorocage.cells(good[:, :1])
    with pytest.raises(TypeError, match="dtype"):
        vorocage.cells(np.array([["a", "b", "c"]] * 5))
    with pytest.raises(TypeError, match="dtype"):
        vorocage.cells(good.astype(complex))
    nan = good.copy()
    nan[7, 1] = np.nan
    with pytest.raises(ValueError, match="point 7"):
        vorocage.cells(nan)
    dup = good.copy()
    dup[13] = dup[4]
    with pytest.raises(ValueError, match="point 4 and point 13 are the same point"):
        vorocage.cells(dup)
    with pytest.raises(ValueError, match="point 4 and point 13 are the same point in the periodic box"):
        vorocage.cells(np.vstack([good[:13], good[4:5] + [1.0, 0.0, 0.0], good[14:]]), box=1.0)
    with pytest.raises(ValueError, match="sides must be finite and positive"):
        vorocage.cells(good, box=-1)
    with pytest.raises(ValueError, match="upper triangular"):
        vorocage.cells(good, box=[[1, 0, 0], [0.1, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="method must be"):
        vorocage.ensemble("bogus", clusters=1)
    with pytest.raises(TypeError, match="unknown method options"):
        vorocage.ensemble("cage", clusters=1, steps=3)
    with pytest.raises(ValueError, match="volume fraction"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # A box wide enough for minimum images (over 2.2 diameters),
            # packed far beyond space.
            crowd = np.random.default_rng(1).random((200, 3))
            vorocage.analyze(crowd, box=1.0, diameters=0.3)


def test_laguerre_cells_equal_the_cli(tmp_path, vorocage_bin):
    rng = np.random.default_rng(8)
    points = rng.random((3000, 3)) * 12.0
    radii = 0.35 * np.exp(rng.normal(0.0, 0.25, 3000))
    np.savetxt(tmp_path / "s.txt", np.column_stack([points, radii]), fmt="%.17g")
    tilted = np.array([[12.0, 1.5, -2.0], [0.0, 12.0, 0.7], [0.0, 0.0, 12.0]])
    for box, flags in ((None, []), (12.0, ["--box", "12"]),
                       (tilted, ["--box", "12", "--tilt", "1.5", "-2", "0.7"])):
        args = [vorocage_bin, "voronoi", "s.txt", "--radii", "--format", "json"] + flags
        cli = json.loads(subprocess.run(args, cwd=tmp_path, check=True, capture_output=True).stdout)
        c = vorocage.cells(points, box=box, radii=radii, areas=True)
        expected = np.array([np.nan if v["volume"] is None else v["volume"] for v in cli["cells"]])
        np.testing.assert_array_equal(c.volumes, expected)
        for i in (0, 17, 2999):
            assert list(c.neighbours(i)) == cli["cells"][i]["neighbours"]
        hidden = (c.volumes == 0) & (np.diff(c.offsets) == 0)
        assert hidden.sum() > 0
    assert c.volumes.sum() == pytest.approx(12.0**3, rel=1e-12)
    equal = vorocage.cells(points, box=12.0, radii=np.full(3000, 0.4))
    np.testing.assert_array_equal(equal.volumes, vorocage.cells(points, box=12.0).volumes)
    with pytest.raises(ValueError, match="radius 5 is -1"):
        vorocage.cells(points[:10], radii=[0.1] * 5 + [-1.0] + [0.1] * 4)
    with pytest.raises(ValueError, match="9 radii for 10 points"):
        vorocage.cells(points[:10], radii=[0.1] * 9)


def test_the_package_agrees_with_the_cli_on_bad_arguments():
    points = np.random.default_rng(3).random((50, 3))
    with pytest.raises(ValueError, match="diameters"):
        vorocage.analyze(points, box=1.0)
    with pytest.raises(ValueError, match="n must be an integer from 0"):
        vorocage.packing(-5)
    with pytest.raises(ValueError, match="threads must be an integer from 1"):
        vorocage.packing(100, threads=-1)
    with pytest.raises(ValueError, match="clusters must be an integer from 1"):
        vorocage.ensemble("cage", clusters=0)
    with pytest.raises(ValueError, match="seed must be an integer from 0"):
        vorocage.cluster("cage", seed=2**64)
    with pytest.raises(TypeError, match="box must be"):
        vorocage.cells(points, box="5")
    names = dir(vorocage)
    assert "json" not in names and "np" not in names


def test_warnings_point_at_the_callers_line():
    points = np.random.default_rng(4).random((200, 3)) * 4.0
    points[0] = [20.0, 1.0, 1.0]
    for call in (lambda: vorocage.cells(points, box=4.0),
                 lambda: vorocage.analyze(points, box=4.0, diameters=0.2, bootstrap=0)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            call()
        outside = [w for w in caught if "outside the box" in str(w.message)]
        assert len(outside) == 1, [str(w.message) for w in caught]
        assert outside[0].filename == __file__


def test_cell_shapes_come_as_named_arrays():
    p = vorocage.packing(200, seed=5)
    spheres = vorocage.analyze(p["positions"], box=p["box"], diameters=p["diameter"],
                               bootstrap=0)["spheres"]
    names = ["beta_surface", "beta_volume"] + [f"{t}_eigenvalue_{k}" for t in ("surface", "volume")
                                               for k in (1, 2, 3)]
    for name in names:
        assert spheres[name].dtype == np.float64 and len(spheres[name]) == 200, name
    beta = spheres["beta_volume"]
    assert ((beta > 0) & (beta <= 1)).all()
    assert (spheres["volume_eigenvalue_1"] <= spheres["volume_eigenvalue_3"]).all()
