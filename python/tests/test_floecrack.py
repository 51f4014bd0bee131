"""Tests of the Python bindings: run with `python -m pytest python/tests` after
`pip install ./python numpy shapely pytest`. The comparisons with the command line use
the `floecrack` binary of target/release (or $FLOECRACK_BIN) and are skipped without it."""

import importlib.metadata
import importlib.resources
import json
import os
import pathlib
import re
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import floecrack


@pytest.fixture
def python_sigint_handler():
    """Python's own SIGINT handler, whatever the process inherited: a process started in the
    background by a non-interactive shell has SIGINT ignored, and then Python installs no
    handler, so `_thread.interrupt_main()` (and Ctrl-C) would do nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO / "examples" / "data"


def cli():
    """The floecrack binary, or None."""
    path = os.environ.get("FLOECRACK_BIN") or str(REPO / "target" / "release" / "floecrack")
    return path if os.path.exists(path) else None


def cli_run(tmp_path, *args):
    """Runs the command line; returns (exit status, stdout, stderr)."""
    p = subprocess.run([cli(), *args], capture_output=True, text=True, cwd=tmp_path)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(scope="module")
def coarse():
    """The paper's uniform floe on a 20 × 20 mesh, ramped (its critical load is 75 kN/m)."""
    return floecrack.Floe.rectangle(1000.0, 1000.0, 20, 20).ramp()


def test_version_is_the_crates():
    cargo = (REPO / "python" / "Cargo.toml").read_text()
    root = (REPO / "Cargo.toml").read_text()
    version = re.search(r'^version = "([^"]+)"', root, re.M).group(1)
    assert floecrack.__version__ == version
    assert re.search(r'^version = "([^"]+)"', cargo, re.M).group(1) == version
    assert importlib.metadata.version("floecrack") == version


def test_the_package_ships_its_type_information():
    # PEP 561: the marker and the stubs of the compiled module are in the installed package.
    package = importlib.resources.files("floecrack")
    assert (package / "py.typed").is_file()
    assert (package / "_native.pyi").is_file()


def test_arrays_shapes_and_dtypes(coarse):
    n, m = 21 * 21, 2 * 20 * 20
    for name, shape, dtype in [("u", (n, 2), np.float64), ("s", (n,), np.float64),
                               ("h", (n,), np.float64), ("stress", (m, 3), np.float64),
                               ("nodes", (n, 2), np.float64), ("triangles", (m, 3), np.int64)]:
        a = getattr(coarse, name)
        assert a.shape == shape, name
        assert a.dtype == dtype, name
        assert a.flags["C_CONTIGUOUS"], name
    assert coarse.triangles.min() == 0 and coarse.triangles.max() == n - 1
    # The structured mesh spans the rectangle; 1 m of uniform ice everywhere.
    assert coarse.nodes.min(axis=0).tolist() == [0.0, 0.0]
    assert coarse.nodes.max(axis=0).tolist() == [1000.0, 1000.0]
    assert np.all(coarse.h == 1.0)
    # The same array each time: made once. The nodal fields are views of the run's own
    # memory (no copy), read-only so that the run's state cannot be changed through them.
    assert coarse.u is coarse.u
    for name in ["u", "s", "h", "nodes"]:
        a = getattr(coarse, name)
        assert not a.flags["WRITEABLE"] and not a.flags["OWNDATA"], name
        with pytest.raises(ValueError):
            a[0] = 0.0
    assert coarse.stress.flags["OWNDATA"] or coarse.stress.base is not None


def test_rectangle_critical_load_and_summary(coarse, tmp_path):
    # As the library's own doc test: 50 m cells break at 75 kN/m.
    assert coarse.critical_load == 75e3
    assert coarse.fractured
    summary = coarse.summary
    assert summary["version"] == floecrack.__version__
    assert summary["mesh"]["nodes"] == 441
    assert len(coarse.pieces) == summary["fragments"]["count"]
    coarse.write(tmp_path / "out")
    written = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert written == summary
    for name in ["config.toml", "fields.vtu", "phase.png", "thickness.png", "ramp.png"]:
        assert (tmp_path / "out" / name).is_file(), name


@pytest.mark.skipif(cli() is None, reason="no floecrack binary")
def test_critical_load_equals_the_clis(coarse, tmp_path):
    status, out, err = cli_run(tmp_path, "run", "--set", "mesh.nx=20", "--set", "mesh.ny=20",
                               "--fields", "none", "--quiet", "--out", "cli")
    assert status == 0, err
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert summary["critical_load"] == coarse.critical_load
    assert [s["load"] for s in summary["steps"]] == [s["load"] for s in coarse.summary["steps"]]


def test_config_dict_is_accepted():
    floe = floecrack.Floe({"floe": {"width": 500.0, "height": 500.0},
                           "mesh": {"nx": 10, "ny": 10},
                           "loading": {"kind": "tension"}})
    resolved = floe.resolved()
    assert resolved["mesh"]["nx"] == 10 and resolved["loading"]["kind"] == "tension"
    result = floe.run()
    assert result.summary["intact_reaction"] > 0
    assert result.u.shape == (121, 2)


def test_shapely_polygon_round_trip():
    shapely = pytest.importorskip("shapely")
    from shapely.geometry import Polygon, shape

    outline = Polygon([(0, 0), (300, 0), (300, 200), (0, 200)])
    floe = floecrack.Floe.from_polygon(outline, cell_size=40.0, fine_cell_size=20.0,
                                       patches={"left": [3], "right": [1]},
                                       loading={"kind": "tension"})
    resolved = floe.resolved()
    assert resolved["floe"]["outline"] == [[0, 0], [300, 0], [300, 200], [0, 200]]
    result = floe.run()
    pieces = [shape(p) for p in result.pieces]
    assert pieces and all(p.is_valid for p in pieces)
    # The pieces tile the floe. A piece's `area` is that of its triangles, its outline is
    # simplified within a cell or two along the crack (Douglas–Peucker, each shared chain once,
    # so the outlines still tile the floe): on this coarse mesh they agree within 5 %.
    assert sum(p.area for p in pieces) == pytest.approx(outline.area, rel=1e-9)
    assert sum(piece.area for piece in result.pieces) == pytest.approx(outline.area, rel=1e-9)
    for p, piece in zip(pieces, result.pieces):
        assert p.area == pytest.approx(piece.area, rel=0.05)
        assert p.distance(shapely.geometry.Point(piece.centroid)) == 0.0
    for c in result.cracks:
        assert shape(c).length > 0
    # A GeoJSON dict gives the same floe.
    same = floecrack.Floe.from_polygon(shapely.geometry.mapping(outline), cell_size=40.0,
                                       fine_cell_size=20.0, patches={"left": [3], "right": [1]},
                                       loading={"kind": "tension"})
    assert same.resolved() == resolved


@pytest.mark.parametrize("make, key, cli_args", [
    (lambda: floecrack.Floe.rectangle(1000, 1000, 0, 20), "mesh.nx", ["--set", "mesh.nx=0"]),
    (lambda: floecrack.Floe({"material": {"poisson_ratio": 0.7}}), "material.poisson_ratio",
     ["--set", "material.poisson_ratio=0.7"]),
    (lambda: floecrack.Floe({"mesh": {"nz": 3}}), None, ["--set", "mesh.nz=3"]),
])
def test_errors_carry_the_clis_message(make, key, cli_args, tmp_path):
    with pytest.raises(ValueError) as e:
        make()
    message = str(e.value)
    if key is not None:
        assert f"`{key}`" in message
    if cli() is not None:
        status, _, err = cli_run(tmp_path, "run", *cli_args, "--out", "cli")
        assert status == 2
        assert message in err


def test_type_errors_name_the_key():
    with pytest.raises(TypeError, match="`mesh.nx`"):
        floecrack.Floe({"mesh": {"nx": object()}})
    with pytest.raises(TypeError, match="geometry"):
        floecrack.Floe.from_polygon(42)
    with pytest.raises(ValueError, match="contacts"):
        floecrack.split({"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 1]]]},
                        np.zeros((2, 3)))


def test_numerical_error_is_an_exception():
    assert issubclass(floecrack.NumericalError, Exception)
    assert floecrack.NumericalError.__module__ == "floecrack"


def test_gil_is_released_during_a_run():
    floe = floecrack.Floe.rectangle(1000, 1000, 40, 40)
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.002)

    thread = threading.Thread(target=tick)
    thread.start()
    time.sleep(0.05)
    started = time.perf_counter()
    floe.ramp()
    finished = time.perf_counter()
    done.set()
    thread.join()
    during = [t for t in ticks if started < t < finished]
    # With the GIL held the other thread could not tick at all during the run (a tick at
    # either end at most); released, it ticks every few milliseconds. A loose bound, so that
    # a busy machine does not fail it.
    assert finished - started > 0.05
    assert len(during) >= 5, (len(during), finished - started)


def test_split_matches_the_cli(tmp_path):
    geometry = json.loads((DATA / "split-floe.geojson").read_text())
    contacts = np.loadtxt(DATA / "contacts.csv", delimiter=",", comments="#", skiprows=4)
    assert contacts.shape == (3, 7)
    config = {"mesh": {"cell_size": 60.0, "fine_cell_size": 20.0}}
    result = floecrack.split(geometry, contacts, width=40.0, config=config)
    assert len(result.pieces) == 1
    piece = result.pieces[0]
    assert piece.parent == "floe-17"
    assert piece.area == pytest.approx(174800.0, rel=1e-9)
    assert piece.mean_thickness == pytest.approx(1.2)
    assert "file" not in result.config["floe"]
    result.write(tmp_path / "split")
    features = json.loads((tmp_path / "split" / "fragments.geojson").read_text())["features"]
    assert features[0]["properties"]["parent"] == "floe-17"
    if cli() is not None:
        status, _, err = cli_run(tmp_path, "split", str(DATA / "split-floe.geojson"),
                                 "--contacts", str(DATA / "contacts.csv"), "--width", "40",
                                 "--set", "mesh.cell_size=60", "--set", "mesh.fine_cell_size=20",
                                 "--out", "cli")
        assert status == 0, err
        summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
        ours = result.summary
        assert summary["mesh"]["nodes"] == ours["mesh"]["nodes"]
        assert [s["load"] for s in summary["steps"]] == [s["load"] for s in ours["steps"]]
        assert summary["fragments"] == ours["fragments"]


def test_keyboard_interrupt_stops_a_run_cleanly(tmp_path, python_sigint_handler):
    import _thread

    floe = floecrack.Floe.rectangle(1000, 1000, 40, 40)
    steps = []

    def interrupt_after_two(index, step):
        steps.append(step)
        if index == 2:
            _thread.interrupt_main()  # as Ctrl-C: SIGINT's handler runs at the next check

    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises(KeyboardInterrupt):
            floe.ramp(start=1e3, step=1e3, progress=interrupt_after_two)
    finally:
        os.chdir(cwd)
    # Stopped at the end of the next step's check, long before the 75 steps to 75 kN/m.
    assert len(steps) == 2
    assert steps[1]["load"] == 2e3
    assert list(tmp_path.iterdir()) == []
    # The interpreter is fine and the floe runs again.
    assert floe.ramp(progress=False).critical_load == pytest.approx(75e3)


def test_progress_callback_sees_every_step_and_its_exceptions_stop_the_run():
    floe = floecrack.Floe.rectangle(1000, 1000, 20, 20)
    seen = []
    result = floe.ramp(progress=lambda i, step: seen.append((i, step["load"])))
    assert seen == [(i + 1, s["load"]) for i, s in enumerate(result.summary["steps"])]

    def fail(index, step):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        floe.ramp(progress=fail)


def rectangle_mesh(result):
    """The nodes, triangles and left and right patches of a run on the structured mesh."""
    nodes, triangles = result.nodes, result.triangles
    x, y = nodes[:, 0], nodes[:, 1]

    def side(on):
        ids = np.flatnonzero(on)
        ids = ids[np.argsort(x[ids] + y[ids])]
        return np.stack([ids[:-1], ids[1:]], axis=1)

    return nodes, triangles, {"left": side(x == 0.0), "right": side(x == 1000.0)}


def test_from_mesh_and_from_gmsh_match_the_structured_mesh(tmp_path):
    structured = floecrack.Floe.rectangle(1000, 1000, 20, 20).ramp(progress=False)
    nodes, triangles, patches = rectangle_mesh(structured)
    floe = floecrack.Floe.from_mesh(nodes, triangles, patches)
    # The mesh is held in memory: no file, none written.
    assert "file" not in floe.resolved()["mesh"]
    result = floe.ramp(progress=False)
    assert result.critical_load == structured.critical_load
    np.testing.assert_array_equal(result.nodes, nodes)
    # The record writes it beside config.toml, and it reads back as the same mesh.
    result.write(tmp_path / "w")
    again = floecrack.Floe.from_gmsh(tmp_path / "w" / "mesh.msh").ramp(progress=False)
    assert again.critical_load == structured.critical_load
    np.testing.assert_array_equal(again.nodes, nodes)
    np.testing.assert_array_equal(again.triangles, result.triangles)
    with pytest.raises(ValueError, match="triangles"):
        floecrack.Floe.from_mesh(nodes, [[0, 1, 10_000]], patches)
    gmsh = floecrack.Floe.from_gmsh(DATA / "floe.msh",
                                    loads=[{"kind": "displacement", "patch": "south", "uy": 0.0,
                                            "ux": 0.0},
                                           {"kind": "traction", "patch": "north",
                                            "traction": [0.0, 1e3]}])
    assert gmsh.resolved()["mesh"]["kind"] == "gmsh"


def test_plot_draws_the_phase_field():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    result = floecrack.Floe.rectangle(1000, 1000, 20, 20).ramp(progress=False)
    fig, ax = plt.subplots()
    assert result.plot(ax) is ax
    assert len(ax.collections) == 1
    assert len(ax.lines) >= len(result.pieces)
    plt.close(fig)


def test_help_reads_well():
    for item in [floecrack, floecrack.Floe, floecrack.Floe.rectangle, floecrack.Floe.from_polygon,
                 floecrack.Floe.from_mesh, floecrack.Floe.from_gmsh, floecrack.Floe.run,
                 floecrack.Floe.ramp, floecrack.split, floecrack.Result, floecrack.Result.plot,
                 floecrack.Result.write, floecrack.Piece, floecrack.Crack,
                 floecrack.NumericalError]:
        assert item.__doc__ and len(item.__doc__) > 40, item


def test_ensemble_is_reproducible_whatever_the_jobs(tmp_path):
    config = {"mesh": {"nx": 20, "ny": 20}, "thickness": {"count": 3}}
    one = floecrack.ensemble(config, samples=3, seed=5, jobs=1, progress=False)
    two = floecrack.ensemble(config, samples=3, seed=5, jobs=2, directory=tmp_path / "e")
    assert one.members == 3 and one.computed == 3 and one.directory is None
    np.testing.assert_array_equal(one.critical_loads, two.critical_loads)
    assert np.isfinite(one.critical_loads).any()
    assert [r["segments"] for r in one.results] == [r["segments"] for r in two.results]
    assert (tmp_path / "e" / "results.csv").is_file()
    again = floecrack.ensemble(config, samples=3, seed=5, directory=tmp_path / "e")
    assert again.skipped == 3 and again.computed == 0
    with pytest.raises(ValueError, match="samples"):
        floecrack.ensemble(config, samples=0, seed=5)
    if cli() is not None:
        status, _, err = cli_run(tmp_path, "ensemble", "--samples", "3", "--seed", "5",
                                 "--set", "mesh.nx=20", "--set", "mesh.ny=20",
                                 "--set", "thickness.count=3", "--quiet", "--out", "cli")
        assert status == 0, err
        floes = [json.loads(p.read_text())
                 for p in sorted((tmp_path / "cli" / "floes").glob("*.json"))]
        assert [f["critical_load"] for f in floes] == [r["critical_load"] for r in one.results]


def test_ensemble_keyboard_interrupt_leaves_a_folder_that_resumes(tmp_path, python_sigint_handler):
    import _thread

    config = {"mesh": {"nx": 10, "ny": 10}, "thickness": {"count": 3}}
    seen = []

    def interrupt(event):
        seen.append(event["kind"])
        if event["kind"] == "finished" and event["done"] == 1:
            _thread.interrupt_main()
            # The main thread looks for signals every 50 ms while the ensemble runs; a 10 x 10
            # floe takes a few milliseconds, so wait here (the GIL released) until it has looked,
            # or the whole ensemble may finish first.
            time.sleep(0.5)

    with pytest.raises(KeyboardInterrupt):
        floecrack.ensemble(config, samples=12, seed=2, jobs=1, directory=tmp_path / "e",
                           progress=interrupt)
    recorded = sorted(p.name for p in (tmp_path / "e" / "floes").iterdir())
    assert 1 <= len(recorded) < 12
    assert all(name.endswith(".json") for name in recorded)
    rest = floecrack.ensemble(config, samples=12, seed=2, jobs=1, directory=tmp_path / "e",
                              progress=False)
    assert rest.skipped == len(recorded) and rest.members == 12


def test_contacts_array_becomes_force_loads():
    geometry = json.loads((DATA / "split-floe.geojson").read_text())
    contacts = np.loadtxt(DATA / "contacts.csv", delimiter=",", comments="#", skiprows=4)
    floe = floecrack.Floe.from_polygon(geometry, cell_size=60.0, fine_cell_size=20.0,
                                       contacts=contacts, contact_width=40.0, support="free",
                                       loading={"kind": "traction-ramp", "start": 0.5,
                                                "step": 0.5, "max": 1.0})
    loads = floe.resolved()["loads"]
    assert [load["kind"] for load in loads] == ["force"] * 3
    assert [load["force"] for load in loads] == contacts[:, 1:3].tolist()
    assert [load["at"] for load in loads] == contacts[:, 3:5].tolist()
    assert all(load["width"] == 40.0 for load in loads)
    result = floe.run(progress=False)
    assert len(result.summary["steps"]) == 2
    with pytest.raises(ValueError, match=r"`loads\[0\].contacts`: row 0 has 3 columns"):
        floecrack.Floe.rectangle(loads=[{"kind": "contacts", "contacts": [[1, 2, 3]]}])


def test_a_mesh_beyond_memory_is_refused_not_a_crash():
    # 400 million nodes need about 3 TB: refused before anything is allocated.
    floe = floecrack.Floe.rectangle(1000, 1000, 20_000, 20_000)
    with pytest.raises(ValueError, match="run: a mesh of about 400040001 nodes needs about"):
        floe.run()
    with pytest.raises(ValueError, match="force=True"):
        floe.ramp()
    with pytest.raises(ValueError, match="ensemble: a mesh of about 400040001 nodes"):
        floecrack.ensemble(floe, samples=1, jobs=1, progress=False)
    # force=True skips the guard (here on a floe that fits, to be run).
    small = floecrack.Floe.rectangle(1000, 1000, 10, 10)
    assert small.run("tension", progress=False, force=True).summary["intact_reaction"] > 0
    assert floecrack.ensemble(small, samples=1, jobs=1, progress=False, force=True).members == 1


def test_an_ensemble_of_a_mesh_in_memory_writes_it_into_its_folder(tmp_path):
    nodes, triangles, patches = rectangle_mesh(
        floecrack.Floe.rectangle(1000, 1000, 10, 10).run("tension", progress=False))
    floe = floecrack.Floe.from_mesh(nodes, triangles, patches, thickness={"count": 3})
    first = floecrack.ensemble(floe, samples=2, seed=4, jobs=1, directory=tmp_path / "e",
                               progress=False)
    assert first.computed == 2
    assert (tmp_path / "e" / "mesh.msh").is_file()
    assert "mesh.msh" in (tmp_path / "e" / "config.toml").read_text()
    again = floecrack.ensemble(floe, samples=2, seed=4, jobs=1, directory=tmp_path / "e",
                               progress=False)
    assert again.skipped == 2
    other = floecrack.Floe.from_mesh(nodes * 2.0, triangles, patches)
    with pytest.raises(ValueError, match="holds another mesh"):
        floecrack.ensemble(other, samples=2, seed=4, directory=tmp_path / "e")
    with pytest.raises(ValueError, match="nodal thickness"):
        floecrack.ensemble(floecrack.Floe.from_mesh(nodes, triangles, patches,
                                                    thickness=np.ones(len(nodes))))


def test_nodal_thickness_array_on_the_rectangle():
    nx, ny = 20, 20
    x = np.linspace(0.0, 1000.0, nx + 1)
    h = np.tile(1.0 - 0.5 * np.exp(-((x - 500.0) / 60.0) ** 2), ny + 1)
    floe = floecrack.Floe.rectangle(1000, 1000, nx, ny, thickness=h)
    result = floe.ramp(progress=False)
    np.testing.assert_allclose(result.h, h, rtol=1e-12)
    same = floecrack.Floe.rectangle(1000, 1000, nx, ny, thickness=h.reshape(ny + 1, nx + 1))
    assert same.ramp(progress=False).critical_load == result.critical_load
    # Thinner ice in the middle breaks below the uniform floe's 75 kN/m.
    assert result.critical_load < 75e3
    with pytest.raises(ValueError, match="440 nodal values for the 441 nodes"):
        floecrack.Floe.rectangle(1000, 1000, nx, ny, thickness=h[:-1])
    # The Delaunay mesh is made by the run: its nodes are not known to give values for.
    triangle = {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 1]]]}
    with pytest.raises(ValueError, match="nodal values need a mesh.*from_mesh"):
        floecrack.Floe.from_polygon(triangle, thickness=h)
    with pytest.raises(ValueError, match="nodal values need a mesh"):
        floecrack.split(triangle, np.zeros((1, 7)), thickness=h)


def thinned(nodes):
    """A thickness with a thin valley along x = 500 m: 1 m, 0.5 m at its bottom."""
    return 1.0 - 0.5 * np.exp(-((nodes[:, 0] - 500.0) / 60.0) ** 2)


def test_nodal_thickness_on_any_mesh_equals_the_gridded_one(tmp_path):
    # The same values at the same nodes three ways: a grid file at exactly the nodes
    # (bilinear interpolation gives back each value at its node), nodal values on the
    # structured mesh, nodal values on the same triangulation given as arrays. All three
    # build the same element integrals from the same nodal h, so the runs agree to
    # round-off (the floor, 1 mm, is far below the values).
    uniform = floecrack.Floe.rectangle(1000, 1000, 20, 20).run("tension", progress=False)
    nodes, triangles, patches = rectangle_mesh(uniform)
    h = thinned(nodes)
    grid = tmp_path / "h.csv"
    grid.write_text("x,y,h\n" + "".join(f"{x!r},{y!r},{v!r}\n"
                                        for (x, y), v in zip(nodes.tolist(), h.tolist())))
    runs = [
        floecrack.Floe.rectangle(1000, 1000, 20, 20,
                                 thickness={"kind": "grid", "file": str(grid)}),
        floecrack.Floe.rectangle(1000, 1000, 20, 20, thickness=h),
        floecrack.Floe.from_mesh(nodes, triangles, patches, thickness=h),
    ]
    results = [floe.ramp(progress=False) for floe in runs]
    assert runs[2].resolved()["thickness"]["kind"] == "nodal"
    # A Gmsh file of the same mesh, with the values in its node order.
    results[2].write(tmp_path / "w")
    gmsh = floecrack.Floe.from_gmsh(tmp_path / "w" / "mesh.msh", thickness=h)
    results.append(gmsh.ramp(progress=False))
    reference = results[0]
    assert reference.critical_load < 75e3
    for result in results[1:]:
        assert result.critical_load == reference.critical_load
        np.testing.assert_allclose(result.h, h, rtol=1e-12)
        for name in ["u", "s"]:
            ours, theirs = getattr(result, name), getattr(reference, name)
            scale = np.abs(theirs).max()
            assert np.abs(ours - theirs).max() <= 1e-12 * scale, name


@pytest.mark.parametrize("bad, words", [
    (lambda h: h[:-1], "440 nodal values for the 441 nodes"),
    (lambda h: np.where(np.arange(len(h)) == 7, -0.5, h), "node 7 has thickness -0.5"),
    (lambda h: np.where(np.arange(len(h)) == 3, np.nan, h), "node 3 has thickness NaN"),
])
def test_bad_nodal_thickness_is_refused_naming_it(bad, words):
    nodes, triangles, patches = rectangle_mesh(
        floecrack.Floe.rectangle(1000, 1000, 20, 20).run("tension", progress=False))
    h = bad(thinned(nodes))
    for make in [lambda: floecrack.Floe.from_mesh(nodes, triangles, patches, thickness=h),
                 lambda: floecrack.Floe.rectangle(1000, 1000, 20, 20, thickness=h)]:
        with pytest.raises(ValueError, match="`thickness`") as e:
            make()
        assert words in str(e.value)
    with pytest.raises(ValueError, match="`thickness`"):
        floecrack.Floe.rectangle(1000, 1000, 20, 20, thickness=np.ones((3, 3)))


@pytest.mark.skipif(cli() is None, reason="no floecrack binary")
def test_a_written_in_memory_run_is_reproduced_by_the_cli(tmp_path):
    uniform = floecrack.Floe.rectangle(1000, 1000, 20, 20).run("tension", progress=False)
    nodes, triangles, patches = rectangle_mesh(uniform)
    result = floecrack.Floe.from_mesh(nodes, triangles, patches,
                                      thickness=thinned(nodes)).ramp(progress=False)
    result.write(tmp_path / "run")
    config = (tmp_path / "run" / "config.toml").read_text()
    assert 'file = "mesh.msh"' in config and 'file = "thickness.csv"' in config
    status, _, err = cli_run(tmp_path, "run", str(tmp_path / "run" / "config.toml"),
                             "--quiet", "--out", "again")
    assert status == 0, err
    summary = json.loads((tmp_path / "again" / "summary.json").read_text())
    ours = result.summary
    assert summary["critical_load"] == ours["critical_load"] < 75e3
    # Each step's field figures (min s, max |u|, the reaction), exactly: the same floe.
    keys = ["load", "iterations", "min_phase", "max_displacement", "reaction"]
    assert ([[s[k] for k in keys] for s in summary["steps"]]
            == [[s[k] for k in keys] for s in ours["steps"]])
    assert summary["thickness"] == ours["thickness"]
    # The written configuration read back from Python gives the same fields.
    again = floecrack.Floe.from_toml(tmp_path / "run" / "config.toml").ramp(progress=False)
    np.testing.assert_array_equal(again.u, result.u)
    np.testing.assert_array_equal(again.s, result.s)
    np.testing.assert_array_equal(again.h, result.h)


def test_ctrl_c_stops_a_long_load_step_within_a_second(python_sigint_handler):
    # One load step near the critical load, without acceleration or early stop, on a
    # 150 × 150 mesh: hundreds of staggered iterations, 20 s or more. The signal comes
    # from another thread after 0.5 s, in the middle of that step.
    floe = floecrack.Floe.rectangle(1000, 1000, 150, 150,
                                    solver={"acceleration": "none", "early_stop": False})
    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    started = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            floe.ramp(start=70e3, step=10e3, max=70e3, progress=False)
    finally:
        timer.cancel()
    stopped = time.perf_counter()
    assert sent, "the run ended before the signal"
    # One staggered iteration at 150 × 150 takes about 0.1 s; 1.5 s leaves room for a
    # busy machine.
    assert stopped - sent[0] < 1.5, (stopped - sent[0], stopped - started)


def test_views_keep_their_run_alive():
    import gc

    u = floecrack.Floe.rectangle(1000, 1000, 10, 10).run("tension", progress=False).u
    gc.collect()
    junk = [np.ones(1000) for _ in range(100)]  # reuse freed memory, if any were freed
    # Tension pulls the left edge by D = 5 mm along −x (eq. 11); the right edge is clamped.
    assert u[0, 0] == pytest.approx(-5e-3)
    assert u[10, 0] == 0.0
    del junk


def test_from_toml_reads_the_examples_as_the_cli_does(tmp_path):
    floe = floecrack.Floe.from_toml(REPO / "examples" / "polygon-hole.toml")
    assert floe.resolved()["floe"]["shape"] == "polygon"
    assert floe.resolved() == floecrack.Floe(floe.resolved()).resolved()
    bad = tmp_path / "bad.toml"
    bad.write_text("[mesh]\nnx = 0\n")
    with pytest.raises(ValueError) as e:
        floecrack.Floe.from_toml(bad)
    assert str(e.value) == f"{bad} line 2: `mesh.nx`: must be at least 1, got 0"
    if cli() is not None:
        status, _, err = cli_run(tmp_path, "run", str(bad), "--out", "cli")
        assert status == 2 and str(e.value) in err


def test_a_configuration_that_contains_itself_is_refused_not_a_crash():
    # A cycle would recurse without end in the conversion (a stack overflow ends the
    # interpreter); it is refused at the 65th level with a ValueError naming the key.
    d = {"mesh": {"nx": 10}}
    d["mesh"]["me"] = d
    with pytest.raises(ValueError, match=r"`mesh\.me\.mesh\.me.*nested more than 64 levels"):
        floecrack.Floe(d)
    loop = []
    loop.append(loop)
    with pytest.raises(ValueError, match="nested more than 64 levels"):
        floecrack.Floe({"thickness": {"segments": loop}})
    # A deep but acyclic nesting is refused the same way, a shallow one is not.
    deep = {"x": 1.0}
    for _ in range(70):
        deep = {"x": deep}
    with pytest.raises(ValueError, match="nested more than 64 levels"):
        floecrack.Floe({"mesh": deep})
    with pytest.raises(ValueError, match="mesh"):
        floecrack.Floe({"mesh": {"x": {"y": 1.0}}})
