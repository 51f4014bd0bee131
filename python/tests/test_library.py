"""Tests of the library's classes from Python (Mesh, Polygon, Problem, the protocols'
runs, fragments): problems built in code against the same problems through the
configuration dict (bit for bit), against the closed forms of MODEL.md's reference values,
and bad input refused with ValueError or TypeError. Coarse meshes keep them fast."""

import math
import pathlib
import tempfile

import numpy as np
import pytest

import floecrack

REPO = pathlib.Path(__file__).resolve().parents[2]

# What a step's record says about the solver (its `seconds` is a timing, not a result).
STEP_KEYS = ["load", "iterations", "converged", "max_phase_change", "min_phase", "max_phase",
             "max_displacement", "reaction", "elastic_energy", "surface_energy", "fractured"]


def steps_of(steps):
    return [[s[k] for k in STEP_KEYS] for s in steps]


def paper_problem(nx=20, ny=20, thickness=1.0):
    """The paper's traction problem built in code: the right edge clamped, the left edge
    pulled by the unit traction along −x (so the load factor is L in N/m)."""
    mesh = floecrack.Mesh.rectangle(1000.0, 1000.0, nx, ny)
    return floecrack.Problem(mesh, thickness).clamp("right").traction("left", (-1.0, 0.0))


def roller_problem(nx, ny, width=1000.0, height=1000.0):
    """The verification floe (MODEL.md, Boundary conditions): u1 = 0 on the right edge and
    u2 = 0 at its lowest node, which leaves the floe in uniform uniaxial stress."""
    mesh = floecrack.Mesh.rectangle(width, height, nx, ny)
    right = mesh.patch_nodes("right")
    lowest = int(right[np.argmin(mesh.nodes[right, 1])])
    return floecrack.Problem(mesh).dirichlet("right", "x").dirichlet([lowest], "y")


def test_a_rectangle_built_in_code_breaks_at_the_configurations_critical_load():
    solution = floecrack.traction_ramp(paper_problem(), progress=False)
    floe = floecrack.Floe.rectangle(1000.0, 1000.0, 20, 20).ramp(progress=False)
    # The same problem, the same solver options and ramp: the same numbers, bit for bit.
    assert solution.critical_load == floe.critical_load == 75e3
    assert steps_of(solution.steps) == steps_of(floe.summary["steps"])
    assert solution.fractured and len(solution.steps) == 15
    # The broken floe: two pieces that tile it (their triangles' areas, exactly).
    pieces = solution.fragments().pieces
    assert len(pieces) == 2
    assert sum(p.area for p in pieces) == pytest.approx(1e6, rel=1e-12)


def test_the_homogeneous_floe_breaks_just_above_its_peak_stress():
    # MODEL.md, Reference values: with a roller right edge and the natural phase condition
    # the discrete state is exactly homogeneous on any mesh, and the traction has its peak
    # at (9/16)·sqrt(E'G/(6ℓ)) = 72.22 kN/m: a ramp in 1 kN/m steps holds at 72, breaks at 73.
    problem = roller_problem(4, 4).traction("left", (-1.0, 0.0))
    problem.phase_boundary = "natural"
    material = problem.material
    assert material.homogeneous_peak_stress == pytest.approx(72.22e3, rel=1e-4)
    solution = floecrack.traction_ramp(problem, start=66e3, step=1e3, max=80e3,
                                       progress=False)
    assert solution.critical_load == 73e3
    held = solution.steps[-2]
    assert held["load"] == 72e3 and not held["fractured"]
    # s on the exact damage branch s = 1/(1 + 2ℓE'e²/G) at the strain e whose stress
    # (s² + η)E'e is the load (bisection on the rising branch, below e_c); the iteration
    # stops at max|Δs| < 1e-6, so s agrees to about that.
    e_mod, g, l, eta = (material.uniaxial_modulus, material.toughness, material.length_scale,
                        material.residual_stiffness)

    def s_of(e):
        return 1.0 / (1.0 + 2.0 * l * e_mod * e * e / g)

    lo, hi = 0.0, 1.0 / math.sqrt(6.0 * l * e_mod / g)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (s_of(mid) ** 2 + eta) * e_mod * mid < held["load"]:
            lo = mid
        else:
            hi = mid
    assert held["min_phase"] == pytest.approx(s_of(lo), abs=1e-5)
    assert held["max_phase"] == pytest.approx(s_of(lo), abs=1e-5)
    # The configuration's own verification example gives the same critical load.
    floe = floecrack.Floe.from_toml(REPO / "examples" / "verify-homogeneous.toml",
                                    mesh={"nx": 4, "ny": 4},
                                    loading={"start": 66e3})
    assert floe.run(progress=False).critical_load == solution.critical_load


def test_a_uniform_strip_under_a_small_traction_is_the_closed_form():
    # 1 kN/m on a 200 m × 50 m strip on rollers, natural phase condition: uniform uniaxial
    # stress σ = L, the damage branch s = 1/(1 + 2ℓE'e²/G) and (s² + η)E'e = L. Far below
    # the peak, s ≈ 1 − 2ℓE'e²/G: e = L/E' to 1e-6.
    problem = roller_problem(8, 2, width=200.0, height=50.0).traction("left", (-1.0, 0.0))
    problem.phase_boundary = "natural"
    load = 1e3
    solution = floecrack.traction_ramp(problem, start=load, step=load, max=load,
                                       probe=("left", (-1.0, 0.0)), progress=False)
    m = problem.material
    e = load / m.uniaxial_modulus
    for _ in range(50):  # the fixed point of (s(e)² + η)E'e = L, a contraction here
        s = 1.0 / (1.0 + 2.0 * m.length_scale * m.uniaxial_modulus * e * e / m.toughness)
        e = load / ((s * s + m.residual_stiffness) * m.uniaxial_modulus)
    step = solution.steps[0]
    assert not solution.fractured and solution.critical_load is None
    # The reaction balances the load L·H. The state ends with a phase half-step, so K(s)u
    # misses the load by about the last change of s (max|Δs| < 1e-6) times its weight in
    # (s² + η): measured 3e-9 of it.
    assert step["reaction"] == pytest.approx(load * 50.0, rel=1e-7)
    # u1 = −e·x' from the right edge: −e·W at the left edge, to the staggered tolerance.
    left = problem.mesh.patch_nodes("left")
    np.testing.assert_allclose(solution.u[left, 0], -e * 200.0, rtol=1e-6)
    np.testing.assert_allclose(solution.s, s, atol=1e-8)
    # The stress is uniform: σxx = L, σyy = σxy = 0.
    np.testing.assert_allclose(solution.stress[:, 0], load, rtol=1e-6)
    assert np.abs(solution.stress[:, 1:]).max() < 1e-6 * load


def test_the_intact_reaction_of_a_strip_is_e_prime_d_over_w():
    # Displacement loading: u1 = −D on the left edge of the floe on rollers. The intact floe
    # (s ≡ 1, so the stiffness is (1 + η) times the ice's) is in uniform uniaxial strain D/W:
    # the reaction is (1 + η)·E'·(D/W)·H exactly (a linear field is in the P1 space), to the
    # linear solve's tolerance.
    d = 5e-3
    problem = roller_problem(10, 10).dirichlet("left", "x", -d)
    solution = floecrack.displacement_loading(problem, probe=("left", (-1.0, 0.0)),
                                              progress=False)
    m = problem.material
    exact = (1.0 + m.residual_stiffness) * m.uniaxial_modulus * d / 1000.0 * 1000.0
    assert solution.intact_reaction == pytest.approx(exact, rel=1e-9)
    assert solution.critical_load is None and len(solution.steps) == 1
    # The configuration's tension with a roller right edge is the same problem: the same
    # numbers, bit for bit.
    floe = floecrack.Floe.rectangle(1000.0, 1000.0, 10, 10, boundary={"right": "roller"})
    run = floe.run("tension", progress=False)
    assert solution.intact_reaction == run.summary["intact_reaction"]
    assert steps_of(solution.steps) == steps_of(run.summary["steps"])
    np.testing.assert_array_equal(solution.u, run.u)
    np.testing.assert_array_equal(solution.s, run.s)


def test_nodal_thickness_from_numpy_without_temporary_files(monkeypatch, tmp_path):
    nx = ny = 20
    x = np.linspace(0.0, 1000.0, nx + 1)
    h = np.tile(1.0 - 0.5 * np.exp(-((x - 500.0) / 60.0) ** 2), ny + 1)

    def no_files(*args, **kwargs):
        raise AssertionError("a temporary file was made")

    for name in ["mkstemp", "mkdtemp", "NamedTemporaryFile", "TemporaryDirectory"]:
        monkeypatch.setattr(tempfile, name, no_files)
    monkeypatch.chdir(tmp_path)
    problem = paper_problem(thickness=h)
    solution = floecrack.traction_ramp(problem, progress=False)
    assert list(tmp_path.iterdir()) == []
    np.testing.assert_array_equal(solution.h, h)
    # A function h(x, y) of the node coordinates gives the same values at the same nodes.
    same = paper_problem(thickness=lambda x, y: 1.0 - 0.5 * np.exp(-((x - 500.0) / 60.0) ** 2))
    again = floecrack.traction_ramp(same, progress=False)
    assert again.critical_load == solution.critical_load < 75e3
    monkeypatch.undo()
    # The configuration with the same nodal values in memory: the same critical load.
    floe = floecrack.Floe.rectangle(1000.0, 1000.0, nx, ny, thickness=h)
    assert floe.ramp(progress=False).critical_load == solution.critical_load


def test_arrays_are_views_and_meshes_round_trip(tmp_path):
    mesh = floecrack.Mesh.rectangle(300.0, 200.0, 6, 4, diagonal="left")
    assert mesh.node_count == 35 and mesh.triangle_count == 48
    nodes = mesh.nodes
    assert nodes.dtype == np.float64 and nodes.shape == (35, 2)
    assert not nodes.flags["WRITEABLE"] and not nodes.flags["OWNDATA"]
    with pytest.raises(ValueError):
        nodes[0, 0] = 1.0
    assert mesh.patch_names == ["left", "right", "bottom", "top"]
    np.testing.assert_array_equal(mesh.patch_nodes("bottom"), np.arange(7))
    assert mesh.patch_length("left") == pytest.approx(200.0)
    # The same mesh from its arrays, and from its Gmsh file.
    patches = {name: mesh.patch(name) for name in mesh.patch_names}
    copy = floecrack.Mesh(mesh.nodes, mesh.triangles, patches)
    np.testing.assert_array_equal(copy.triangles, mesh.triangles)
    mesh.write_gmsh(tmp_path / "m.msh")
    read = floecrack.Mesh.from_gmsh(tmp_path / "m.msh")
    np.testing.assert_array_equal(read.nodes, mesh.nodes)
    assert read.patch_names == mesh.patch_names
    # Clockwise triangles are turned, and counted.
    turned = floecrack.Mesh(mesh.nodes, mesh.triangles[:, [0, 2, 1]])
    assert turned.reoriented == 48


def test_polygon_meshes_name_their_edges():
    shapely = pytest.importorskip("shapely.geometry")
    outline = shapely.Polygon([(0, 0), (300, 0), (300, 200), (0, 200)],
                              holes=[[(100, 80), (100, 120), (140, 120), (140, 80)]])
    polygon = floecrack.Polygon(outline)
    assert polygon.area == pytest.approx(outline.area)
    assert shapely.shape(polygon).equals(outline)
    # The hole was given counter-clockwise: it is stored clockwise, the ice on its left.
    hole = polygon.holes[0]
    twice_area = np.sum(hole[:, 0] * np.roll(hole[:, 1], -1) - np.roll(hole[:, 0], -1) * hole[:, 1])
    assert twice_area < 0
    mesh = floecrack.Mesh.from_polygon(polygon, 40.0, 10.0, refine_near=[((100, 100), 30.0)],
                                       patches={"left": [3], "right": [1],
                                                "hole": [f"hole-0-edge-{k}" for k in range(4)]})
    assert {"left", "right", "hole", "edge-0"} <= set(mesh.patch_names)
    assert mesh.patch_length("hole") == pytest.approx(160.0)
    assert mesh.quality["smallest_angle"] >= 25.0 - 1e-9
    # The same polygon, the same mesh (the mesher is deterministic).
    again = floecrack.Mesh.from_polygon(outline, 40.0, 10.0, refine_near=[((100, 100), 30.0)])
    np.testing.assert_array_equal(again.nodes, mesh.nodes)
    # A free floe pulled apart by balanced point forces: nothing holds it, and the force
    # through the right edge is the force pulling it. The smoothed point loads' moment is not
    # exactly zero on this mesh; inertia relief balances it by body forces over the whole
    # floe, which shift the edge's force by about 1e-6 of it.
    problem = floecrack.Problem(mesh)
    problem.support = "free"
    problem.point_force((0.0, 100.0), (-1.0, 0.0), 20.0).point_force((300.0, 100.0),
                                                                      (1.0, 0.0), 20.0)
    solution = floecrack.traction_ramp(problem, start=1e3, step=1e3, max=1e3,
                                       probe=("right", (1.0, 0.0)), progress=False)
    assert not solution.fractured
    assert solution.steps[0]["reaction"] == pytest.approx(1e3, rel=1e-5)


def test_fragments_of_any_phase_field():
    mesh = floecrack.Mesh.rectangle(100.0, 100.0, 20, 20)
    x = mesh.nodes[:, 0]
    s = np.where(np.abs(x - 50.0) < 1.0, 0.0, 1.0)  # a crack along x = 50 m
    pieces = floecrack.fragments(mesh, s, thickness=0.5, density=900.0)
    assert len(pieces) == 2 and len(pieces.cracks) == 1
    assert sorted(p.area for p in pieces.pieces) == pytest.approx([5000.0, 5000.0])
    assert all(p.mass == pytest.approx(900.0 * 0.5 * p.area) for p in pieces.pieces)
    assert pieces.cracks[0].length == pytest.approx(100.0) and pieces.cracks[0].spans
    assert pieces.triangle_fragment.shape == (800,)
    whole = floecrack.fragments(mesh, np.ones(mesh.node_count))
    assert len(whole) == 1


def test_progress_sees_every_step_of_a_problem_run():
    seen = []
    solution = floecrack.traction_ramp(paper_problem(10, 10), start=2e4, step=2e4,
                                       progress=lambda i, step: seen.append((i, step["load"])))
    assert seen == [(i + 1, s["load"]) for i, s in enumerate(solution.steps)]

    def fail(index, step):
        raise RuntimeError("stop here")

    # An exception of the callback stops the run (as Ctrl-C does) and is raised.
    with pytest.raises(RuntimeError, match="stop here"):
        floecrack.traction_ramp(paper_problem(10, 10), progress=fail)


def test_memory_limit_error_is_one_typed_value_error():
    assert issubclass(floecrack.MemoryLimitError, ValueError)
    assert floecrack.MemoryLimitError.__module__ == "floecrack"
    floe = floecrack.Floe.rectangle(1000, 1000, 20_000, 20_000)
    for refuse in [lambda: floe.run(progress=False),
                   lambda: floecrack.ensemble(floe, samples=1, jobs=1, progress=False)]:
        with pytest.raises(floecrack.MemoryLimitError, match="force=True"):
            refuse()


def mesh4():
    return floecrack.Mesh.rectangle(100.0, 100.0, 4, 4)


@pytest.mark.parametrize("make, error, words", [
    (lambda: floecrack.Mesh.rectangle(100, 100, 0, 4), ValueError, "`nx`"),
    (lambda: floecrack.Mesh.rectangle(-1, 100, 4, 4), ValueError, "`width`"),
    (lambda: floecrack.Mesh.rectangle(100, 100, 4, 4, diagonal="up"), ValueError, "diagonal"),
    (lambda: floecrack.Mesh.rectangle(1e-9, 100, 1, 1), ValueError, "too thin"),
    (lambda: floecrack.Mesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 3]]), ValueError, "node 3"),
    (lambda: floecrack.Mesh([[0, 0], [1, 0], [2, 0]], [[0, 1, 2]]), ValueError, "zero area"),
    (lambda: floecrack.Mesh("nodes", [[0, 1, 2]]), TypeError, "`nodes`"),
    (lambda: floecrack.Mesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 2.5]]), TypeError, "triangles"),
    (lambda: floecrack.Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]), ValueError, "intersects"),
    (lambda: floecrack.Polygon([(0, 0), (1, 0)]), ValueError, "at least 3"),
    (lambda: floecrack.Polygon([1, 2, 3]), ValueError, "(n, 2)"),
    (lambda: floecrack.Mesh.from_polygon([(0, 0), (1, 0), (0, 1)], -1.0), ValueError,
     "cell_size"),
    (lambda: floecrack.Mesh.from_polygon([(0, 0), (1, 0), (0, 1)], 0.5,
                                         patches={"x": ["edge-7"]}), ValueError, "edge-7"),
    (lambda: floecrack.Problem("mesh"), TypeError, "`mesh`"),
    (lambda: floecrack.Problem(mesh4(), thickness="thick"), TypeError, "`thickness`"),
    (lambda: floecrack.Problem(mesh4(), thickness=-1.0), ValueError, "`thickness`"),
    (lambda: floecrack.Problem(mesh4(), thickness=np.ones(24)), ValueError,
     "24 nodal values for the 25 nodes"),
    (lambda: floecrack.Problem(mesh4(), thickness=np.where(np.arange(25) == 3, np.nan, 1.0)),
     ValueError, "node 3"),
    (lambda: floecrack.Problem(mesh4()).traction("north", (1, 0)), ValueError, "`north`"),
    (lambda: floecrack.Problem(mesh4()).traction("left", (math.nan, 0)), ValueError,
     "not finite"),
    (lambda: floecrack.Problem(mesh4()).traction("left", "ab"), TypeError, "`traction`"),
    (lambda: floecrack.Problem(mesh4()).dirichlet("left", "z"), ValueError, "`component`"),
    (lambda: floecrack.Problem(mesh4()).dirichlet([99]), ValueError, "node 99"),
    (lambda: floecrack.Problem(mesh4()).dirichlet([-1]), ValueError, "at least 0"),
    (lambda: floecrack.Problem(mesh4()).nodal_force(1.5, (1, 0)), TypeError, "`node`"),
    (lambda: floecrack.Problem(mesh4()).point_force((50, 300), (1, 0), 5.0), ValueError,
     "from the boundary"),
    (lambda: setattr(floecrack.Problem(mesh4()), "support", "floating"), ValueError,
     "`support`"),
    (lambda: setattr(floecrack.Problem(mesh4()).clamp("left"), "support", "free"), ValueError,
     "free floe"),
    (lambda: floecrack.Material(poisson_ratio=0.7), ValueError, "`poisson_ratio`"),
    (lambda: floecrack.Material(toughness=0.0), ValueError, "`toughness`"),
    (lambda: floecrack.Material(model="at3"), ValueError, "`model`"),
    (lambda: floecrack.SolverOptions(acceleration="fast"), ValueError, "`acceleration`"),
    (lambda: floecrack.SolverOptions(anderson_depth=0), ValueError, "`anderson_depth`"),
    (lambda: floecrack.RampOptions(step=0.0), ValueError, "`step`"),
    (lambda: floecrack.RampOptions(start=10.0, max=5.0), ValueError, "`max`"),
    (lambda: floecrack.RampOptions(search="guess"), ValueError, "`search`"),
    (lambda: floecrack.traction_ramp(paper_problem(4, 4), probe=np.ones(3)), ValueError,
     "`probe`"),
    (lambda: floecrack.traction_ramp(floecrack.Problem(mesh4()).clamp("right")), ValueError,
     "no net force"),
    (lambda: floecrack.traction_ramp(paper_problem(4, 4), floecrack.RampOptions(), step=1.0),
     TypeError, "not both"),
    (lambda: floecrack.fragments(mesh4(), np.ones(3)), ValueError, "3 phase-field values"),
])
def test_bad_input_is_refused_with_value_or_type_errors(make, error, words):
    with pytest.raises(error) as e:
        make()
    assert words in str(e.value)


def test_a_refused_change_leaves_the_problem_as_it_was():
    problem = floecrack.Problem(mesh4()).clamp("right")
    with pytest.raises(ValueError):
        problem.traction("nowhere", (1.0, 0.0))
    with pytest.raises(ValueError):
        problem.support = "free"
    assert problem.support == "held"
    assert repr(problem) == "floecrack.Problem(nodes=25, dirichlet=1, loads=0, support='held')"
