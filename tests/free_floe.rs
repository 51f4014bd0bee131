//! Free-floating floes (`Support::Free`): inertia relief balances the loads' net force and
//! torque by the rigid-body acceleration, three pinned dofs remove the rigid motions, and
//! their reactions vanish, so the pins do not load the floe (docs/model.md, Free floes).

use floecrack::mesh::{Diagonal, Mesh};
use floecrack::physics::material::Material;
use floecrack::physics::thickness::Thickness;
use floecrack::post;
use floecrack::problem::{Component, Dirichlet, Load, Problem, Support};
use floecrack::solver::{SolverOptions, Staggered};

fn rectangle() -> Mesh {
    Mesh::rectangle(200.0, 100.0, 20, 10, Diagonal::Right)
}

fn solved(problem: Problem) -> Staggered {
    let mut solver = Staggered::new(problem, SolverOptions::plain()).expect("set-up");
    solver.set_load_factor(1.0);
    solver.solve_displacement().expect("elasticity solve");
    solver
}

/// Net force and torque (about the origin) of nodal forces.
fn resultant(mesh: &Mesh, f: &[f64]) -> ([f64; 2], f64) {
    let mut force = [0.0, 0.0];
    let mut torque = 0.0;
    for (k, x) in mesh.nodes().iter().enumerate() {
        force[0] += f[2 * k];
        force[1] += f[2 * k + 1];
        torque += x[0] * f[2 * k + 1] - x[1] * f[2 * k];
    }
    (force, torque)
}

#[test]
fn an_equilibrated_pull_on_a_free_floe_gives_the_held_floes_uniform_stress() {
    let traction = 1e4;
    let free = solved(
        Problem::new(rectangle(), Thickness::uniform(0.5), Material::default())
            .support(Support::Free)
            .load(Load::traction("left", [-traction, 0.0]))
            .load(Load::traction("right", [traction, 0.0])),
    );
    // The equivalent held floe: right edge on rollers, its lowest node held in y.
    let held = solved(
        Problem::new(rectangle(), Thickness::uniform(0.5), Material::default())
            .dirichlet(Dirichlet::patch("right", Component::X, 0.0))
            .dirichlet(Dirichlet::nodes(vec![20], Component::Y, 0.0))
            .load(Load::traction("left", [-traction, 0.0])),
    );
    // Equilibrated loads need no relief: the body force vanishes to round-off.
    let relief = post::inertia_relief(free.discretisation(), free.loads());
    let total = traction * 100.0;
    assert!(relief.acceleration[0].abs() * relief.mass < 1e-9 * total);
    assert!(relief.angular_acceleration.abs() * relief.polar_moment < 1e-9 * total * 100.0);
    // Both are in uniform uniaxial stress σxx = traction (N/m), exact in P1: round-off only.
    let (a, b) = (
        post::element_fields(free.discretisation(), free.state()),
        post::element_fields(held.discretisation(), held.state()),
    );
    // The reported stress is the degraded membrane stress (1 + η)·h·σ, which balances the
    // traction exactly.
    let scale = traction;
    for (sa, sb) in a.stress.iter().zip(&b.stress) {
        for c in 0..3 {
            assert!((sa[c] - sb[c]).abs() < 1e-8 * scale, "{sa:?} vs {sb:?}");
        }
        assert!((sa[0] - scale).abs() < 1e-8 * scale);
    }
}

#[test]
fn an_unbalanced_load_is_relieved_and_the_pins_carry_nothing() {
    // A point force near one corner and a shearing traction: net force and torque.
    let problem = Problem::new(rectangle(), Thickness::uniform(1.0), Material::default())
        .support(Support::Free)
        .load(Load::Point {
            at: [150.0, -2.0],
            force: [3e5, 8e5],
            width: 20.0,
        })
        .load(Load::traction("top", [2e3, 0.0]));
    let applied = problem.nodal_loads().expect("loads");
    let (force, torque) = resultant(&problem.mesh, &applied);
    assert!(force[1] > 7e5 && torque.abs() > 1e7);
    let pins = problem.rigid_pins();
    let solver = solved(problem);
    let mesh = solver.mesh();
    // The relieved loads (applied + body force) are self-equilibrated to round-off.
    let (f, t) = resultant(mesh, solver.loads());
    assert!(f[0].abs() < 1e-9 * force[1] && f[1].abs() < 1e-9 * force[1]);
    assert!(t.abs() < 1e-9 * torque.abs());
    // The relief is m·a0 = F and I·α = T.
    let relief = post::inertia_relief(solver.discretisation(), &applied);
    assert!((relief.mass * relief.acceleration[1] - force[1]).abs() < 1e-9 * force[1]);
    assert!((relief.mass - 917.0 * 200.0 * 100.0).abs() < 1e-9 * relief.mass);
    // The pins' reactions vanish: they hold the floe in place without loading it.
    for dof in pins {
        let mut w = vec![0.0; solver.loads().len()];
        w[dof] = 1.0;
        let r = post::reaction(solver.discretisation(), solver.state(), solver.loads(), &w);
        assert!(r.abs() < 1e-8 * force[1], "pin {dof}: {r} N");
    }
    // The fracture test sees deformation only: a rigid drift added to u is fitted exactly
    // (rigid motions are linear, so the least-squares fit recovers them to round-off) and
    // the deformation left is unchanged.
    let before = solver.max_displacement();
    let rigid = post::RigidMotion {
        centre: [0.0, 0.0],
        translation: [5.0, -3.0],
        rotation: 1e-3,
    };
    let mut state = solver.state().clone();
    let fit0 = post::rigid_fit(solver.discretisation(), &state);
    for (u, x) in state.u.chunks_exact_mut(2).zip(mesh.nodes()) {
        let r = rigid.at(*x);
        u[0] += r[0];
        u[1] += r[1];
    }
    let fit = post::rigid_fit(solver.discretisation(), &state);
    assert!((fit.rotation - fit0.rotation - 1e-3).abs() < 1e-12);
    let mut worst: f64 = 0.0;
    for (u, x) in state.u.chunks_exact(2).zip(mesh.nodes()) {
        let r = fit.at(*x);
        worst = worst.max((u[0] - r[0]).hypot(u[1] - r[1]));
    }
    assert!(
        (worst - before).abs() < 1e-9 * before.max(1e-12) + 1e-12,
        "{worst} vs {before}"
    );
}
