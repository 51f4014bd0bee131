//! The element kernels of the two half-steps (docs/model.md, Staggered minimisation), in one place:
//! each fills one element's matrix from the element's data, so that a new energy (a split, a
//! history field) changes a kernel and nothing of the assembly around it.

use super::{Elements, sym3, unit_stiffness};
use crate::physics::material::{FractureModel, Material, ToughnessScaling, split};
use crate::problem::PhaseMass;

/// The degraded elasticity matrix of element `t` for the nodal phase values `s`:
/// ∫(s²+η)h times the unit P1 stiffness (local dof 2i + a is component a of node i), N/m.
#[inline]
pub fn elasticity_matrix(
    elements: &Elements,
    t: usize,
    s: [f64; 3],
    material: &Material,
) -> [[f64; 6]; 6] {
    let weight = elements.degraded_thickness(t, s, material.residual_stiffness);
    let mut k = unit_stiffness(&elements.grad[t], material.lambda, material.mu);
    for row in &mut k {
        for v in row.iter_mut() {
            *v *= weight;
        }
    }
    k
}

/// G_t/G, the toughness of element `t` relative to G (docs/model.md, Toughness scaling): 1, or
/// h̄_t/h_ref with h̄_t = ∫_t h/|t| the element's mean thickness (exact for P1 h).
#[inline]
pub fn toughness_factor(elements: &Elements, t: usize, material: &Material) -> f64 {
    match material.toughness_scaling {
        ToughnessScaling::None => 1.0,
        ToughnessScaling::Thickness => {
            elements.thickness_integral[t] / elements.area[t] / material.reference_thickness
        }
    }
}

/// The AT1 onset energy per unit area of element `t`, 3G_t/(16ℓ₀) with ℓ₀ = 2ℓ, J/m²: the
/// driving energy h·Ψ at which the homogeneous AT1 state starts to damage (docs/model.md, AT1).
#[inline]
pub fn at1_onset_energy(elements: &Elements, t: usize, material: &Material) -> f64 {
    3.0 * material.toughness * toughness_factor(elements, t, material)
        / (16.0 * 2.0 * material.length_scale)
}

/// The element of the full split's displacement step (docs/model.md, Tension–compression split)
/// at the strain `e` of element `t`: the tangent Bᵀ(w⁺D⁺ + w⁻D⁻)B (N/m), the internal
/// force Bᵀ(w⁺σ⁺ + w⁻σ⁻) (N, per local dof 2i + a) and the energy w⁺Ψ⁺ + w⁻Ψ⁻ (J), with
/// w⁺ = ∫(s²+η)h and w⁻ = ∫h. The tangent is symmetric positive semidefinite and returned in
/// full.
#[inline]
pub fn split_elasticity(
    elements: &Elements,
    t: usize,
    s: [f64; 3],
    e: [f64; 3],
    material: &Material,
) -> ([[f64; 6]; 6], [f64; 6], f64) {
    let degraded = elements.degraded_thickness(t, s, material.residual_stiffness);
    let intact = elements.thickness_integral[t];
    let r = material.split_response(e);
    let full = split::isotropic_tangent(material.lambda, material.mu);
    let mut d = [[0.0; 3]; 3];
    let mut sigma = [0.0; 3];
    for i in 0..3 {
        for j in 0..3 {
            d[i][j] =
                degraded * r.tangent_plus[i][j] + intact * (full[i][j] - r.tangent_plus[i][j]);
        }
        sigma[i] = degraded * r.stress_plus[i] + intact * r.stress_minus[i];
    }
    // B: rows [ε11, ε22, 2ε12], column 2i + a for component a of node i.
    let g = &elements.grad[t];
    let mut b = [[0.0; 6]; 3];
    for i in 0..3 {
        b[0][2 * i] = g[i][0];
        b[1][2 * i + 1] = g[i][1];
        b[2][2 * i] = g[i][1];
        b[2][2 * i + 1] = g[i][0];
    }
    let mut db = [[0.0; 6]; 3];
    for i in 0..3 {
        for q in 0..6 {
            db[i][q] = (0..3).map(|j| d[i][j] * b[j][q]).sum();
        }
    }
    let mut k = [[0.0; 6]; 6];
    let mut force = [0.0; 6];
    for p in 0..6 {
        for q in 0..=p {
            k[p][q] = (0..3).map(|i| b[i][p] * db[i][q]).sum();
            k[q][p] = k[p][q];
        }
        force[p] = (0..3).map(|i| b[i][p] * sigma[i]).sum();
    }
    let energy = degraded * r.energy_plus + intact * r.energy_minus;
    (k, force, energy)
}

/// The phase-field matrix of element `t`: the Hessian of the energy in s divided by 2G
/// (docs/model.md, eqs. 7 and AT1), with ψ the driving density per metre of thickness (J/m³) and
/// g_t = G_t/G ([`toughness_factor`]). AT2: g_t(ℓ∫∇N_i·∇N_j + ∫N_iN_j/(4ℓ)) +
/// (ψ/G)∫h N_iN_j; AT1: g_t(3ℓ₀/8)∫∇N_i·∇N_j + (ψ/G)∫h N_iN_j. The mass terms are consistent
/// or lumped. Symmetric, returned in full.
#[inline]
pub fn phase_matrix(
    elements: &Elements,
    t: usize,
    psi: f64,
    material: &Material,
    mass: PhaseMass,
) -> [[f64; 3]; 3] {
    let weight = toughness_factor(elements, t, material);
    let l = material.length_scale;
    let (gradient, quarter_inv_l) = match material.model {
        FractureModel::At2 => (l, 1.0 / (4.0 * l)),
        // 3ℓ₀/8 with ℓ₀ = 2ℓ; the linear term d/ℓ₀ has no second derivative.
        FractureModel::At1 => (0.75 * l, 0.0),
    };
    let inv_g = 1.0 / material.toughness;
    let area = elements.area[t];
    let g = &elements.grad[t];
    let mh = &elements.thickness_mass[t];
    let mut a = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            a[i][j] = weight * (gradient * area * (g[i][0] * g[j][0] + g[i][1] * g[j][1]));
        }
    }
    match mass {
        PhaseMass::Consistent => {
            for i in 0..3 {
                for j in 0..=i {
                    let m = if i == j { area / 6.0 } else { area / 12.0 };
                    a[i][j] += weight * (m * quarter_inv_l) + psi * inv_g * mh[sym3(i, j)];
                }
            }
        }
        PhaseMass::Lumped => {
            for i in 0..3 {
                let row: f64 = (0..3).map(|j| mh[sym3(i, j)]).sum();
                a[i][i] += weight * (area / 3.0 * quarter_inv_l) + psi * inv_g * row;
            }
        }
    }
    // The upper triangle mirrors the lower one.
    (a[0][1], a[0][2], a[1][2]) = (a[1][0], a[2][0], a[2][1]);
    a
}

/// The right-hand side of the phase equation on element `t`, per node (minus the gradient of
/// the energy at s = 0, divided by 2G): g_t∫N_i/(4ℓ) for AT2 (the same for both masses: the
/// lumped mass has the consistent row sums), g_t(3/(16ℓ₀))∫N_i for AT1.
#[inline]
pub fn phase_load(elements: &Elements, t: usize, material: &Material) -> f64 {
    let weight = toughness_factor(elements, t, material);
    let l = material.length_scale;
    let coefficient = match material.model {
        FractureModel::At2 => 1.0 / (4.0 * l),
        FractureModel::At1 => 3.0 / (16.0 * 2.0 * l),
    };
    weight * (elements.area[t] / 3.0 * coefficient)
}

/// The surface energy of element `t` divided by G (multiply by G for J): AT2
/// g_t∫((1−s)²/(4ℓ) + ℓ|∇s|²) with the same mass integration as [`phase_matrix`]; AT1
/// g_t(3/8)∫(d/ℓ₀ + ℓ₀|∇s|²), d = 1 − s, ℓ₀ = 2ℓ (∫d exact for P1).
#[inline]
pub fn surface_energy(
    elements: &Elements,
    t: usize,
    s: [f64; 3],
    material: &Material,
    mass: PhaseMass,
) -> f64 {
    let weight = toughness_factor(elements, t, material);
    let l = material.length_scale;
    let area = elements.area[t];
    let g = &elements.grad[t];
    let d = s.map(|v| 1.0 - v);
    let grad = [
        s[0] * g[0][0] + s[1] * g[1][0] + s[2] * g[2][0],
        s[0] * g[0][1] + s[1] * g[1][1] + s[2] * g[2][1],
    ];
    let gradient2 = grad[0] * grad[0] + grad[1] * grad[1];
    match material.model {
        FractureModel::At2 => {
            let m = match mass {
                PhaseMass::Consistent => {
                    let sum = d[0] + d[1] + d[2];
                    area / 12.0 * (sum * sum + d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
                }
                PhaseMass::Lumped => area / 3.0 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]),
            };
            weight * (m / (4.0 * l) + l * area * gradient2)
        }
        FractureModel::At1 => {
            let l0 = 2.0 * l;
            weight * (0.375 * (area / 3.0 * (d[0] + d[1] + d[2]) / l0 + l0 * area * gradient2))
        }
    }
}
