//! Post-processing of a state, computed in one place for the summary, the VTU writer, the
//! pictures and the tests: the energies (docs/model.md, eq. 3), forces on any set of nodes in any
//! direction, and Ψ and the degraded stress per element; [`fragments`] finds the pieces a
//! broken floe has split into.
//!
//! Entry points: [`elastic_energy`], [`elastic_force`] and [`element_fields`] on a state;
//! [`fragments::fragments`] for the pieces.

pub mod contacts;
pub mod fragments;

use crate::fem::{Discretisation, kernels, sym3, unit_stiffness};
use crate::fem::{Elements, elasticity_dofs};
use crate::problem::State;

/// The elastic energy the displacement half-step minimises, J: ∫ (s²+η) Ψ(u) dx (Ψ = ½σ:ε,
/// whatever drives the phase field) without a split or with the hybrid one, and
/// ∫ (s²+η) Ψ⁺(u) + Ψ⁻(u) dx with the full split (docs/model.md, Tension–compression split).
pub fn elastic_energy(d: &Discretisation, state: &State) -> f64 {
    let (mesh, el, material) = (&d.problem.mesh, &d.elements, &d.problem.material);
    let eta = material.residual_stiffness;
    mesh.triangles()
        .iter()
        .enumerate()
        .map(|(t, nodes)| {
            let strain = el.strain(t, *nodes, &state.u);
            material.element_energy(
                strain,
                el.degraded_thickness(t, nodes.map(|n| state.s[n]), eta),
                el.thickness_integral[t],
            )
        })
        .sum()
}

/// G ∫ ((1−s)²/(4ℓ) + ℓ|∇s|²) dx, J, with the mass integration of the phase-field matrix.
pub fn surface_energy(d: &Discretisation, state: &State) -> f64 {
    let (mesh, el, material) = (&d.problem.mesh, &d.elements, &d.problem.material);
    let mass = d.problem.model.phase_mass;
    let total: f64 = mesh
        .triangles()
        .iter()
        .enumerate()
        .map(|(t, nodes)| kernels::surface_energy(el, t, nodes.map(|n| state.s[n]), material, mass))
        .sum();
    material.toughness * total
}

/// The work of nodal forces `loads` (N per dof) on the displacement `u`, Σ f·u, J.
pub fn external_work(loads: &[f64], u: &[f64]) -> f64 {
    loads.iter().zip(u).map(|(f, u)| f * u).sum()
}

/// Σ_d w_d (K(s) u)_d over the dofs with a non-zero weight in `weights` (one per
/// displacement dof): the elastic force of the ice on those dofs, N (with the full split,
/// the internal force of its energy instead of K(s)u). With the weights of a
/// patch's nodes along a unit direction it is the force the floe transmits through that
/// patch in that direction; at a free dof it equals the applied load (equilibrium), at a held
/// one it is the support's reaction plus the applied load.
pub fn elastic_force(d: &Discretisation, state: &State, weights: &[f64]) -> f64 {
    let (mesh, el, material) = (&d.problem.mesh, &d.elements, &d.problem.material);
    let eta = material.residual_stiffness;
    let mut total = 0.0;
    for (t, nodes) in mesh.triangles().iter().enumerate() {
        let local = elasticity_dofs(nodes);
        if local.iter().all(|&dof| weights[dof] == 0.0) {
            continue;
        }
        if !material.linear_elasticity() {
            let strain = el.strain(t, *nodes, &state.u);
            let (_, force, _) =
                kernels::split_elasticity(el, t, nodes.map(|n| state.s[n]), strain, material);
            for p in 0..6 {
                total += weights[local[p]] * force[p];
            }
            continue;
        }
        let weight = el.degraded_thickness(t, nodes.map(|n| state.s[n]), eta);
        let k = unit_stiffness(&el.grad[t], material.lambda, material.mu);
        for p in 0..6 {
            let w = weights[local[p]];
            if w != 0.0 {
                total += w * (weight * (0..6).map(|q| k[p][q] * state.u[local[q]]).sum::<f64>());
            }
        }
    }
    total
}

/// The weights (one per displacement dof) that select `nodes` along the unit `direction`,
/// for [`elastic_force`] and [`reaction`].
pub fn node_weights(node_count: usize, nodes: &[usize], direction: [f64; 2]) -> Vec<f64> {
    let mut w = vec![0.0; 2 * node_count];
    for &n in nodes {
        w[2 * n] = direction[0];
        w[2 * n + 1] = direction[1];
    }
    w
}

/// The support's reaction on the weighted dofs, Σ w_d (K(s)u − f)_d, N: zero on free dofs
/// (to the solver's tolerance), and on held ones the force the support exerts on the floe.
pub fn reaction(d: &Discretisation, state: &State, loads: &[f64], weights: &[f64]) -> f64 {
    let applied: f64 = weights.iter().zip(loads).map(|(w, f)| w * f).sum();
    elastic_force(d, state, weights) - applied
}

/// Where and how close a state is to the AT1 onset of damage (docs/model.md, The elastic check).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OnsetCheck {
    /// The model of the run; for `at2`, which has no elastic threshold, the numbers are
    /// those AT1 would have with the same G and ℓ.
    pub model: crate::physics::material::FractureModel,
    /// max over elements of r_t = h̄_t·Ψ_t / (3G_t/(16ℓ₀)), Ψ_t the driving density.
    pub ratio: f64,
    /// The element of the largest ratio.
    pub element: usize,
    /// Its centroid, m.
    pub point: [f64; 2],
    /// The load factor at which damage would start, 1/√r (Ψ is quadratic in the load).
    pub onset_load_factor: f64,
}

/// The AT1 onset ratio of every element and its largest: r_t = h̄_t Ψ_t / (3G_t/(16ℓ₀)),
/// with Ψ_t the driving density per metre of thickness of the state's u and h̄_t the
/// element's mean thickness; r ≥ 1 where the homogeneous AT1 state would damage.
pub fn onset_check(d: &Discretisation, state: &State) -> OnsetCheck {
    let (mesh, el, material) = (&d.problem.mesh, &d.elements, &d.problem.material);
    let (mut ratio, mut element) = (0.0f64, 0);
    for (t, nodes) in mesh.triangles().iter().enumerate() {
        let psi = material.driving_density(el.strain(t, *nodes, &state.u));
        let mean_h = el.thickness_integral[t] / el.area[t];
        let r = mean_h * psi / kernels::at1_onset_energy(el, t, material);
        if r > ratio {
            (ratio, element) = (r, t);
        }
    }
    let p = mesh.triangles()[element].map(|n| mesh.nodes()[n]);
    OnsetCheck {
        model: material.model,
        ratio,
        element,
        point: [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ],
        onset_load_factor: 1.0 / ratio.sqrt(),
    }
}

/// Per element: Ψ = ½σ:ε for the element's mean thickness (J/m²) and the degraded membrane
/// stress (s²+η)·h·σ averaged over the element (N/m; xx, yy, xy); with the full split the
/// stress is (s²+η)·h·σ⁺ + h·σ⁻, the stress of the energy the u-step minimises.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementFields {
    /// Ψ per element, J/m².
    pub psi: Vec<f64>,
    /// The degraded membrane stress per element, N/m: [xx, yy, xy].
    pub stress: Vec<[f64; 3]>,
}

/// [`ElementFields`] of a state.
pub fn element_fields(d: &Discretisation, state: &State) -> ElementFields {
    let (mesh, el, material): (_, &Elements, _) =
        (&d.problem.mesh, &d.elements, &d.problem.material);
    let eta = material.residual_stiffness;
    let mut psi = Vec::with_capacity(mesh.triangles().len());
    let mut stress = Vec::with_capacity(mesh.triangles().len());
    for (t, nodes) in mesh.triangles().iter().enumerate() {
        let strain = el.strain(t, *nodes, &state.u);
        let mean_h = el.thickness_integral[t] / el.area[t];
        psi.push(material.energy_density(strain) * mean_h);
        let degraded = el.degraded_thickness(t, nodes.map(|n| state.s[n]), eta);
        if material.linear_elasticity() {
            let weight = degraded / el.area[t];
            let sigma = material.stress(strain);
            stress.push(sigma.map(|c| weight * c));
        } else {
            let sigma = material.element_stress(strain, degraded, el.thickness_integral[t]);
            stress.push(sigma.map(|c| c / el.area[t]));
        }
    }
    ElementFields { psi, stress }
}

/// The rigid-body acceleration that balances a free floe's loads (inertia relief, docs/model.md):
/// a(x) = a0 + α ẑ × (x − x_c), from m·a0 = F and I_c·α = T_c, and the nodal loads of the
/// body force −ρ h a(x) that make the loads self-equilibrated.
#[derive(Debug, Clone, PartialEq)]
pub struct InertiaRelief {
    /// ρ∫h, kg.
    pub mass: f64,
    /// The centre of mass x_c, m.
    pub centre: [f64; 2],
    /// ρ∫h |x − x_c|², kg m².
    pub polar_moment: f64,
    /// a0, m/s².
    pub acceleration: [f64; 2],
    /// α, 1/s².
    pub angular_acceleration: f64,
    /// The body force's consistent nodal loads, N per displacement dof.
    pub nodal_loads: Vec<f64>,
}

/// The inertia relief of the nodal forces `loads` on the floe of `d`. Since a(x) is linear and
/// h is P1, ∫ρh a N_i = ρ Σ_j M^h_ij a(x_j) exactly, and the mass, centre and polar moment
/// are integrated with the same M^h, so the relieved loads have zero net force and torque to
/// round-off.
pub fn inertia_relief(d: &Discretisation, loads: &[f64]) -> InertiaRelief {
    let (mesh, el) = (&d.problem.mesh, &d.elements);
    let rho = d.problem.material.density;
    let x = mesh.nodes();
    // Σ over element pairs (i, j) of M^h_ij g(i, j).
    let pair_sum = |g: &dyn Fn(usize, usize) -> f64| -> f64 {
        let mut total = 0.0;
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let m = &el.thickness_mass[t];
            for i in 0..3 {
                for j in 0..3 {
                    total += m[sym3(i, j)] * g(nodes[i], nodes[j]);
                }
            }
        }
        total
    };
    let mass = rho * pair_sum(&|_, _| 1.0);
    let centre = [
        rho * pair_sum(&|_, j| x[j][0]) / mass,
        rho * pair_sum(&|_, j| x[j][1]) / mass,
    ];
    let r = |k: usize| [x[k][0] - centre[0], x[k][1] - centre[1]];
    let polar_moment = rho
        * pair_sum(&|i, j| {
            let (a, b) = (r(i), r(j));
            a[0] * b[0] + a[1] * b[1]
        });
    let (mut force, mut torque) = ([0.0, 0.0], 0.0);
    for (k, f) in loads.chunks_exact(2).enumerate() {
        force[0] += f[0];
        force[1] += f[1];
        let rk = r(k);
        torque += rk[0] * f[1] - rk[1] * f[0];
    }
    let acceleration = [force[0] / mass, force[1] / mass];
    let angular_acceleration = torque / polar_moment;
    let a = |k: usize| {
        let rk = r(k);
        [
            acceleration[0] - angular_acceleration * rk[1],
            acceleration[1] + angular_acceleration * rk[0],
        ]
    };
    let mut nodal_loads = vec![0.0; loads.len()];
    for (t, nodes) in mesh.triangles().iter().enumerate() {
        let m = &el.thickness_mass[t];
        for i in 0..3 {
            for j in 0..3 {
                let aj = a(nodes[j]);
                let w = rho * m[sym3(i, j)];
                nodal_loads[2 * nodes[i]] -= w * aj[0];
                nodal_loads[2 * nodes[i] + 1] -= w * aj[1];
            }
        }
    }
    InertiaRelief {
        mass,
        centre,
        polar_moment,
        acceleration,
        angular_acceleration,
        nodal_loads,
    }
}

/// A rigid motion: a translation and a small rotation θ about `centre`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMotion {
    /// m.
    pub centre: [f64; 2],
    /// m.
    pub translation: [f64; 2],
    /// rad.
    pub rotation: f64,
}

impl RigidMotion {
    /// The displacement of the point `x`, m.
    pub fn at(&self, x: [f64; 2]) -> [f64; 2] {
        let r = [x[0] - self.centre[0], x[1] - self.centre[1]];
        [
            self.translation[0] - self.rotation * r[1],
            self.translation[1] + self.rotation * r[0],
        ]
    }
}

/// The rigid motion nearest to the state's displacement in the mass-weighted least-squares
/// sense (lumped nodal masses ρ Σ_j M^h_ij): what a free floe does as a whole.
pub fn rigid_fit(d: &Discretisation, state: &State) -> RigidMotion {
    let (mesh, el) = (&d.problem.mesh, &d.elements);
    let mut m = vec![0.0; mesh.node_count()];
    for (t, nodes) in mesh.triangles().iter().enumerate() {
        let mh = &el.thickness_mass[t];
        for i in 0..3 {
            m[nodes[i]] += (0..3).map(|j| mh[sym3(i, j)]).sum::<f64>();
        }
    }
    let x = mesh.nodes();
    let total: f64 = m.iter().sum();
    let mut centre = [0.0, 0.0];
    let mut translation = [0.0, 0.0];
    for k in 0..m.len() {
        for c in 0..2 {
            centre[c] += m[k] * x[k][c] / total;
            translation[c] += m[k] * state.u[2 * k + c] / total;
        }
    }
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..m.len() {
        let r = [x[k][0] - centre[0], x[k][1] - centre[1]];
        let v = [
            state.u[2 * k] - translation[0],
            state.u[2 * k + 1] - translation[1],
        ];
        num += m[k] * (r[0] * v[1] - r[1] * v[0]);
        den += m[k] * (r[0] * r[0] + r[1] * r[1]);
    }
    RigidMotion {
        centre,
        translation,
        rotation: if den > 0.0 { num / den } else { 0.0 },
    }
}
