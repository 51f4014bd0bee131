//! The tension–compression split of the energy density (docs/model.md, Tension–compression
//! split): Ψ = Ψ⁺ + Ψ⁻ for the stored λ, μ (per metre of thickness), its two stresses and
//! their tangents, in 2D.
//!
//! Strains are `[ε11, ε22, ε12]` (tensor shear). Tangents are 3 × 3 matrices D with
//! σ = D·[ε11, ε22, 2ε12]: the engineering shear strain in the third column, so that an
//! element matrix is Bᵀ D B with the usual P1 strain–displacement matrix B.
//!
//! - Volumetric–deviatoric (Amor, Marigo & Maurini 2009), with the 2D bulk modulus
//!   K = λ + μ: Ψ⁺ = ½K⟨tr ε⟩₊² + μ ε_dev:ε_dev, Ψ⁻ = ½K⟨tr ε⟩₋², ε_dev = ε − ½tr(ε) I.
//! - Spectral (Miehe, Welschinger & Hofacker 2010), ε = Σ ε_i n_i⊗n_i:
//!   Ψ± = ½λ⟨tr ε⟩±² + μ Σ ⟨ε_i⟩±².
//!
//! Both parts are convex in ε and sum to Ψ exactly, so D⁺ and D⁻ = D − D⁺ are positive
//! semidefinite and add up to the isotropic D.

use serde::{Deserialize, Serialize};

/// Which part of the energy density is degraded by s² + η and drives the phase field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Split {
    /// No split: all of Ψ (the paper).
    None,
    /// Amor, Marigo & Maurini (2009): volumetric compression is not degraded.
    VolumetricDeviatoric,
    /// Miehe, Welschinger & Hofacker (2010): principal compressive strains are not degraded.
    Spectral,
}

impl Split {
    /// The name the configuration uses (`"volumetric-deviatoric"`).
    pub fn name(self) -> &'static str {
        match self {
            Split::None => "none",
            Split::VolumetricDeviatoric => "volumetric-deviatoric",
            Split::Spectral => "spectral",
        }
    }
}

/// How a split enters the displacement half-step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SplitMode {
    /// The u-step minimises ∫h[(s²+η)Ψ⁺ + Ψ⁻] − work (piecewise quadratic: Newton).
    Full,
    /// Ambati, Gerasimov & De Lorenzis (2015): the u-step degrades all of Ψ (linear), Ψ⁺
    /// drives s, and s is reset to 1 at nodes where Ψ⁺ < Ψ⁻ on every element around.
    Hybrid,
}

/// Ψ⁺ and Ψ⁻ of one strain with their stresses and the tangent of the positive part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitResponse {
    /// Ψ⁺, J/m² per metre of thickness (J/m³).
    pub energy_plus: f64,
    /// Ψ⁻, J/m³.
    pub energy_minus: f64,
    /// σ⁺ = ∂Ψ⁺/∂ε, `[σ11, σ22, σ12]`, Pa.
    pub stress_plus: [f64; 3],
    /// σ⁻ = ∂Ψ⁻/∂ε, Pa.
    pub stress_minus: [f64; 3],
    /// D⁺ = ∂σ⁺/∂[ε11, ε22, 2ε12], Pa (D⁻ = D − D⁺).
    pub tangent_plus: [[f64; 3]; 3],
}

/// The isotropic tangent D = λ 1⊗1 + 2μ I_sym in the engineering-shear convention.
pub fn isotropic_tangent(lambda: f64, mu: f64) -> [[f64; 3]; 3] {
    [
        [lambda + 2.0 * mu, lambda, 0.0],
        [lambda, lambda + 2.0 * mu, 0.0],
        [0.0, 0.0, mu],
    ]
}

/// The principal strains ε1 ≥ ε2 of `e` and the Voigt vectors of P1 = n1⊗n1,
/// P2 = n2⊗n2 and Q = (n1⊗n2 + n2⊗n1)/√2 (an orthonormal basis of symmetric tensors with
/// P1 and P2), `[A11, A22, A12]`. For equal eigenvalues any basis does: the axes are taken.
pub fn principal(e: [f64; 3]) -> ([f64; 2], [[f64; 3]; 3]) {
    let mean = 0.5 * (e[0] + e[1]);
    let half_difference = 0.5 * (e[0] - e[1]);
    let radius = half_difference.hypot(e[2]);
    let (cos2, sin2) = if radius > 0.0 {
        (half_difference / radius, e[2] / radius)
    } else {
        (1.0, 0.0)
    };
    let r = std::f64::consts::FRAC_1_SQRT_2;
    (
        [mean + radius, mean - radius],
        [
            [0.5 * (1.0 + cos2), 0.5 * (1.0 - cos2), 0.5 * sin2],
            [0.5 * (1.0 - cos2), 0.5 * (1.0 + cos2), -0.5 * sin2],
            [-r * sin2, r * sin2, r * cos2],
        ],
    )
}

/// The split response of the strain `e` for the Lamé parameters λ, μ (docs/model.md,
/// Tension–compression split). `Split::None` puts all of Ψ into Ψ⁺. At a kink (tr ε = 0, an
/// eigenvalue 0) the tangent takes the tensile side; the energy is C¹ there, so either side
/// is a valid generalised Hessian.
pub fn response(split: Split, lambda: f64, mu: f64, e: [f64; 3]) -> SplitResponse {
    let tr = e[0] + e[1];
    let full = isotropic_tangent(lambda, mu);
    let energy = 0.5 * lambda * tr * tr + mu * (e[0] * e[0] + e[1] * e[1] + 2.0 * e[2] * e[2]);
    let stress = [
        lambda * tr + 2.0 * mu * e[0],
        lambda * tr + 2.0 * mu * e[1],
        2.0 * mu * e[2],
    ];
    let (energy_plus, stress_plus, tangent_plus) = match split {
        Split::None => (energy, stress, full),
        Split::VolumetricDeviatoric => {
            let k = lambda + mu;
            let tension = tr >= 0.0;
            let tr_plus = tr.max(0.0);
            // ε_dev:ε_dev = ε:ε − ½ tr², written without the cancellation.
            let d = 0.5 * (e[0] - e[1]);
            let dev_sq = 2.0 * (d * d + e[2] * e[2]);
            let energy_plus = 0.5 * k * tr_plus * tr_plus + mu * dev_sq;
            let stress_plus = [
                k * tr_plus + 2.0 * mu * d,
                k * tr_plus - 2.0 * mu * d,
                2.0 * mu * e[2],
            ];
            // K H(tr) 1⊗1 + 2μ (I_sym − ½ 1⊗1).
            let kv = if tension { k } else { 0.0 };
            let tangent_plus = [
                [kv + mu, kv - mu, 0.0],
                [kv - mu, kv + mu, 0.0],
                [0.0, 0.0, mu],
            ];
            (energy_plus, stress_plus, tangent_plus)
        }
        Split::Spectral => {
            let ([e1, e2], [p1, p2, q]) = principal(e);
            let tr_plus = tr.max(0.0);
            let (a1, a2) = (e1.max(0.0), e2.max(0.0));
            let energy_plus = 0.5 * lambda * tr_plus * tr_plus + mu * (a1 * a1 + a2 * a2);
            // Σ⟨ε_i⟩₊ P_i: all of ε when both are tensile (exact, no round-off from the
            // eigenvectors), nothing when both are compressive.
            let positive_part = if e2 >= 0.0 {
                e
            } else if e1 > 0.0 {
                [e1 * p1[0], e1 * p1[1], e1 * p1[2]]
            } else {
                [0.0; 3]
            };
            let stress_plus = [
                lambda * tr_plus + 2.0 * mu * positive_part[0],
                lambda * tr_plus + 2.0 * mu * positive_part[1],
                2.0 * mu * positive_part[2],
            ];
            // d(Σ⟨ε_i⟩₊P_i)/dε = H(ε1) P1⊗P1 + H(ε2) P2⊗P2 + θ Q⊗Q, with
            // θ = (⟨ε1⟩₊ − ⟨ε2⟩₊)/(ε1 − ε2): 1 when both are tensile (the equal-eigenvalue
            // limit included), 0 when both are compressive, ε1/(ε1 − ε2) ∈ (0, 1] across
            // zero, where ε1 − ε2 ≥ ε1 > 0 so the quotient has no cancellation.
            let (h1, h2, theta) = if e2 >= 0.0 {
                (1.0, 1.0, 1.0)
            } else if e1 >= 0.0 {
                (1.0, 0.0, if e1 > 0.0 { e1 / (e1 - e2) } else { 0.0 })
            } else {
                (0.0, 0.0, 0.0)
            };
            let lv = if tr >= 0.0 { lambda } else { 0.0 };
            let mut tangent_plus = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    let one = if i < 2 && j < 2 { 1.0 } else { 0.0 };
                    // B⊗B of a symmetric tensor B is b bᵀ with b = [B11, B22, B12]: the
                    // engineering shear pairs with B12 in B:ε = B11ε11 + B22ε22 + B12·2ε12.
                    let projection = h1 * p1[i] * p1[j] + h2 * p2[i] * p2[j] + theta * q[i] * q[j];
                    tangent_plus[i][j] = lv * one + 2.0 * mu * projection;
                }
            }
            (energy_plus, stress_plus, tangent_plus)
        }
    };
    SplitResponse {
        energy_plus,
        energy_minus: energy - energy_plus,
        stress_plus,
        stress_minus: [
            stress[0] - stress_plus[0],
            stress[1] - stress_plus[1],
            stress[2] - stress_plus[2],
        ],
        tangent_plus,
    }
}
