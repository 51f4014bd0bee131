//! Post-processing of a state, computed in one place for the summary, the VTU writer, the
//! pictures and the tests: the energies (MODEL.md, eq. 3), forces on any set of nodes in any
//! direction, and Ψ and the degraded stress per element.

use crate::fem::{Discretisation, kernels, unit_stiffness};
use crate::fem::{Elements, elasticity_dofs};
use crate::problem::State;

/// ∫ (s²+η) Ψ(u) dx, J (Ψ = ½σ:ε, whatever drives the phase field).
pub fn elastic_energy(d: &Discretisation, state: &State) -> f64 {
    let (mesh, el, material) = (&d.problem.mesh, &d.elements, &d.problem.material);
    let eta = material.residual_stiffness;
    mesh.triangles()
        .iter()
        .enumerate()
        .map(|(t, nodes)| {
            let strain = el.strain(t, *nodes, &state.u);
            el.degraded_thickness(t, nodes.map(|n| state.s[n]), eta)
                * material.energy_density(strain)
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
/// displacement dof): the elastic force of the ice on those dofs, N. With the weights of a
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

/// Per element: Ψ = ½σ:ε for the element's mean thickness (J/m²) and the degraded membrane
/// stress (s²+η)·h·σ averaged over the element (N/m; xx, yy, xy).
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
        let weight = el.degraded_thickness(t, nodes.map(|n| state.s[n]), eta) / el.area[t];
        let sigma = material.stress(strain);
        stress.push(sigma.map(|c| weight * c));
    }
    ElementFields { psi, stress }
}
