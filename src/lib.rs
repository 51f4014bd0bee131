//! floecrack: phase-field brittle fracture of sea-ice floes (Dinh, Giannakis, Slawinska,
//! Stadler, "Phase-field Models of Floe Fracture in Sea Ice"). The model and every convention
//! (units, signs, the paper's ambiguities settled) are those of `docs/model.md`.
//!
//! The modules are levels, lowest first, and each uses only its own level and those below
//! (`tests/layering.rs` checks it). The numerics take data, not the configuration:
//! [`geometry`] (floe outlines, validated polygons with holes) → [`mesh`] (a validated
//! triangulation with named boundary patches) → [`physics`] (material, thickness) → a
//! [`problem::Problem`] (Dirichlet conditions and loads as data) → [`linalg`] and [`fem`]
//! (SPD systems, element kernels and dof maps) → [`post`] (energies, forces on any patch, Ψ
//! and stress per element, fragments) → the [`solver`] (the two half-steps and the staggered
//! loop) → [`protocols`] (displacement loading, the traction ramp, the settled crack, and
//! [`protocols::run`]). Above them, [`io`] reads the configuration once and writes results,
//! [`plot`] draws, and [`study`] turns a [`io::config::Config`] into an
//! [`study::experiment::Experiment`] and runs floes, galleries, ensembles and splits.
//!
//! # Example: the paper's uniform floe, built in code
//!
//! A 1 km floe of 1 m ice on a coarse 20 × 20 mesh, clamped on its right edge and pulled on
//! its left edge by a traction raised in steps of 5 kN/m until it breaks (paper section 3.3).
//! The load is the unit traction 1 N/m, so the load factor is the traction L in N/m.
//!
//! ```
//! use floecrack::physics::material::Material;
//! use floecrack::mesh::{Diagonal, Mesh};
//! use floecrack::post;
//! use floecrack::problem::{Component, Dirichlet, Load, Problem};
//! use floecrack::protocols::{self, RampOptions};
//! use floecrack::solver::{SolverOptions, Staggered};
//! use floecrack::physics::thickness::Thickness;
//!
//! let mesh = Mesh::rectangle(1000.0, 1000.0, 20, 20, Diagonal::Right);
//! let left = mesh.patch_nodes("left").expect("the structured mesh names its sides");
//! let problem = Problem::new(mesh, Thickness::uniform(1.0), Material::default())
//!     .dirichlet(Dirichlet::patch("right", Component::Both, 0.0))
//!     .load(Load::traction("left", [-1.0, 0.0]));
//! let nodes = problem.mesh.node_count();
//! let mut solver = Staggered::new(problem, SolverOptions::default())?;
//! // The force through the left edge along −x is reported as each step's reaction.
//! let probe = post::node_weights(nodes, &left, [-1.0, 0.0]);
//! let ramp = protocols::traction_ramp(&mut solver, &probe, &RampOptions::default(), |_, _| {})?;
//! let critical = ramp.critical_load.expect("the floe breaks below 100 kN/m");
//! println!("critical load {} kN/m after {} load steps", critical / 1e3, ramp.steps.len());
//! // 50 m cells make the floe stiffer than the paper's mesh (60 kN/m there).
//! assert_eq!(critical, 75e3);
//! # Ok::<(), floecrack::solver::SolverError>(())
//! ```

/// The crate's version (`floecrack --version`, `summary.json`, `floecrack.__version__`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

// The levels, lowest first: a module uses only the levels above it in this list
// (tests/layering.rs checks it).
pub mod fem;
pub mod geometry;
pub mod io;
pub mod linalg;
pub mod mesh;
pub mod physics;
pub mod plot;
pub mod post;
pub mod problem;
pub mod protocols;
pub mod solver;
pub mod study;
