//! Elastic and fracture constants (docs/model.md, Unknowns and energy).
//!
//! Lamé parameters are stored per metre of thickness (Pa); the floe's λ(x) = h(x)·λ and
//! μ(x) = h(x)·μ (eq. 8) in N/m. Strains are `[ε11, ε22, ε12]` (tensor shear component).

use serde::{Deserialize, Serialize};

pub mod split;

pub use split::{Split, SplitMode, SplitResponse};

/// The paper's constants (docs/model.md): E in Pa, ν, G in J/m², ℓ in m, η.
pub const PAPER_YOUNGS_MODULUS: f64 = 9e9;
pub const PAPER_POISSON_RATIO: f64 = 0.3;
pub const PAPER_TOUGHNESS: f64 = 10.0;
pub const PAPER_LENGTH_SCALE: f64 = 1.0;
pub const PAPER_RESIDUAL_STIFFNESS: f64 = 1e-6;
/// The density of sea ice, kg/m³ (used for the rigid-body inertia of free floes and the
/// masses of fragments).
pub const ICE_DENSITY: f64 = 917.0;

/// How the Lamé parameters follow from E and ν (docs/model.md, Unknowns and energy).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Lame {
    /// Paper eq. 8 literally (the plane-strain λ).
    Paper,
    /// λ replaced by 2λμ/(λ+2μ) = h·Eν/(1−ν²).
    PlaneStress,
}

/// Which energy density drives the phase field (docs/model.md, Unknowns and energy).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PsiForm {
    /// Ψ = ½σ:ε = ½λ tr(ε)² + μ ε:ε, consistent with eqs. 1 and 6.
    Consistent,
    /// Paper eq. 2 as printed: ½[λ tr(ε)² + μ tr(ε²)]; drives the phase field only.
    PaperLiteral,
}

/// The crack-surface energy of the phase field (docs/model.md, AT1), d = 1 − s, ℓ₀ = 2ℓ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FractureModel {
    /// G/2 ∫(d²/ℓ₀ + ℓ₀|∇d|²) = G∫((1−s)²/(4ℓ) + ℓ|∇s|²) (paper eq. 3): damage at any load.
    At2,
    /// (3G/8) ∫(d/ℓ₀ + ℓ₀|∇d|²) with 0 ≤ d ≤ 1: an elastic stage up to the onset
    /// h·Ψ = 3G/(16ℓ₀).
    At1,
}

/// How the toughness follows the thickness (docs/model.md, Toughness scaling).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ToughnessScaling {
    /// G everywhere (the paper).
    None,
    /// G·h/h_ref: per element G·h̄_t/h_ref with h̄_t the element's mean thickness.
    Thickness,
}

/// The material of a floe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// λ per metre of thickness, Pa.
    pub lambda: f64,
    /// μ per metre of thickness, Pa.
    pub mu: f64,
    /// G, J/m².
    pub toughness: f64,
    /// ℓ, m.
    pub length_scale: f64,
    /// η.
    pub residual_stiffness: f64,
    /// Which Ψ drives the phase field (without a split; with one, Ψ⁺ drives it and `psi`
    /// must be `Consistent`: the configuration refuses the pair).
    pub psi: PsiForm,
    /// The tension–compression split of Ψ (docs/model.md, Tension–compression split).
    pub split: Split,
    /// How a split enters the displacement half-step (unused without a split).
    pub split_mode: SplitMode,
    /// ρ, kg/m³.
    pub density: f64,
    /// The crack-surface energy: AT2 (the paper's) or AT1 (docs/model.md, AT1).
    pub model: FractureModel,
    /// How G varies with the thickness (docs/model.md, Toughness scaling).
    pub toughness_scaling: ToughnessScaling,
    /// h_ref of the thickness scaling, m.
    pub reference_thickness: f64,
}

impl Default for Material {
    /// The paper's ice (docs/model.md): E = 9e9 Pa, ν = 0.3 with eq. 8's λ, G = 10 J/m², ℓ = 1 m,
    /// η = 1e-6, Ψ = ½σ:ε.
    fn default() -> Self {
        Material::new(PAPER_YOUNGS_MODULUS, PAPER_POISSON_RATIO, Lame::Paper)
    }
}

impl Material {
    /// Ice of Young's modulus `youngs_modulus` (Pa) and Poisson ratio `poisson_ratio`, its λ
    /// taken as `lame` says, with the paper's fracture constants (G = 10 J/m², ℓ = 1 m,
    /// η = 1e-6, consistent Ψ, no split); set the public fields to change those.
    pub fn new(youngs_modulus: f64, poisson_ratio: f64, lame: Lame) -> Material {
        let (e, nu) = (youngs_modulus, poisson_ratio);
        let mu = e / (2.0 * (1.0 + nu));
        let lambda = match lame {
            Lame::Paper => e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            Lame::PlaneStress => e * nu / (1.0 - nu * nu),
        };
        Material {
            lambda,
            mu,
            toughness: PAPER_TOUGHNESS,
            length_scale: PAPER_LENGTH_SCALE,
            residual_stiffness: PAPER_RESIDUAL_STIFFNESS,
            psi: PsiForm::Consistent,
            split: Split::None,
            split_mode: SplitMode::Full,
            density: ICE_DENSITY,
            model: FractureModel::At2,
            toughness_scaling: ToughnessScaling::None,
            reference_thickness: 1.0,
        }
    }

    /// The modulus of uniform uniaxial stress (σ22 = 0) per metre of thickness:
    /// E' = 4μ(λ+μ)/(λ+2μ), Pa.
    pub fn uniaxial_modulus(&self) -> f64 {
        4.0 * self.mu * (self.lambda + self.mu) / (self.lambda + 2.0 * self.mu)
    }

    /// Ψ = ½λ tr(ε)² + μ ε:ε per metre of thickness (J/m³; times h gives J/m²).
    pub fn energy_density(&self, e: [f64; 3]) -> f64 {
        let tr = e[0] + e[1];
        0.5 * self.lambda * tr * tr + self.mu * (e[0] * e[0] + e[1] * e[1] + 2.0 * e[2] * e[2])
    }

    /// The energy density that drives the phase field, per metre of thickness: Ψ⁺ with a
    /// split, otherwise the Ψ of `material.psi`.
    pub fn driving_density(&self, e: [f64; 3]) -> f64 {
        if self.split != Split::None {
            return self.split_response(e).energy_plus;
        }
        match self.psi {
            PsiForm::Consistent => self.energy_density(e),
            PsiForm::PaperLiteral => {
                let tr = e[0] + e[1];
                0.5 * (self.lambda * tr * tr
                    + self.mu * (e[0] * e[0] + e[1] * e[1] + 2.0 * e[2] * e[2]))
            }
        }
    }

    /// Ψ⁺, Ψ⁻, their stresses and the tangent of Ψ⁺ for the strain `e`, per metre of
    /// thickness (docs/model.md, Tension–compression split).
    pub fn split_response(&self, e: [f64; 3]) -> SplitResponse {
        split::response(self.split, self.lambda, self.mu, e)
    }

    /// Whether the displacement half-step is linear: no split, or the hybrid one (all of Ψ
    /// degraded in the u-step).
    pub fn linear_elasticity(&self) -> bool {
        self.split == Split::None || self.split_mode == SplitMode::Hybrid
    }

    /// Whether the hybrid split resets s to 1 where Ψ⁺ < Ψ⁻.
    pub fn hybrid_reset(&self) -> bool {
        self.split != Split::None && self.split_mode == SplitMode::Hybrid
    }

    /// The elastic energy the displacement half-step minimises, of an element of constant
    /// strain `e` with degraded weight `degraded` = ∫(s²+η)h and `intact` = ∫h (m³), J:
    /// `degraded`·Ψ when that step is linear, `degraded`·Ψ⁺ + `intact`·Ψ⁻ in full mode.
    pub fn element_energy(&self, e: [f64; 3], degraded: f64, intact: f64) -> f64 {
        if self.linear_elasticity() {
            degraded * self.energy_density(e)
        } else {
            let r = self.split_response(e);
            degraded * r.energy_plus + intact * r.energy_minus
        }
    }

    /// The stress of [`Material::element_energy`]'s energy integrated over the element,
    /// ∂E_e/∂ε, `[σ11, σ22, σ12]` times m³ (divide by the area for N/m).
    pub fn element_stress(&self, e: [f64; 3], degraded: f64, intact: f64) -> [f64; 3] {
        if self.linear_elasticity() {
            self.stress(e).map(|c| degraded * c)
        } else {
            let r = self.split_response(e);
            [0, 1, 2].map(|i| degraded * r.stress_plus[i] + intact * r.stress_minus[i])
        }
    }

    /// σ = λ tr(ε) I + 2μ ε per metre of thickness, `[σ11, σ22, σ12]`, Pa.
    pub fn stress(&self, e: [f64; 3]) -> [f64; 3] {
        let tr = e[0] + e[1];
        [
            self.lambda * tr + 2.0 * self.mu * e[0],
            self.lambda * tr + 2.0 * self.mu * e[1],
            2.0 * self.mu * e[2],
        ]
    }

    /// The peak stress of the homogeneous uniaxial damage branch for h = 1 and η → 0:
    /// (9/16)·sqrt(E'G/(6ℓ)), N/m (docs/model.md, Reference values).
    pub fn homogeneous_peak_stress(&self) -> f64 {
        9.0 / 16.0 * (self.uniaxial_modulus() * self.toughness / (6.0 * self.length_scale)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_moduli_and_peaks() {
        // docs/model.md reference values, quoted to four digits.
        let paper = Material::default();
        assert!((paper.uniaxial_modulus() / 9.890e9 - 1.0).abs() < 1e-4);
        assert!((paper.homogeneous_peak_stress() / 72.22e3 - 1.0).abs() < 1e-4);
        let ps = Material::new(9e9, 0.3, Lame::PlaneStress);
        // Plane stress: E' = E exactly.
        assert!((ps.uniaxial_modulus() / 9.0e9 - 1.0).abs() < 1e-12);
        assert!((ps.homogeneous_peak_stress() / 68.89e3 - 1.0).abs() < 1e-4);
    }

    /// Strains that exercise every branch of both splits: tension and compression in the
    /// trace, principal strains of either sign, and near-equal principal strains.
    const STRAINS: [[f64; 3]; 8] = [
        [1e-4, -3e-5, 2e-5],
        [-1e-4, 3e-5, -2e-5],
        [2e-5, 1e-5, 3e-5],
        [-2e-5, -1e-5, 3e-6],
        [1e-4, -9e-5, 0.0],
        [3e-5, 3e-5 + 1e-11, 1e-12],
        [-3e-5, -3e-5 - 1e-11, -1e-12],
        [1e-5, -2e-5, -4e-5],
    ];

    #[test]
    fn split_parts_sum_to_the_energy_and_stress() {
        let m = Material::default();
        for split in [Split::VolumetricDeviatoric, Split::Spectral] {
            for e in STRAINS {
                let r = split::response(split, m.lambda, m.mu, e);
                let psi = m.energy_density(e);
                // Both parts are non-negative (convex and zero at ε = 0) and sum to Ψ: a
                // few ulps of Ψ for the cancellation in Ψ − Ψ⁺.
                assert!(r.energy_plus >= 0.0 && r.energy_minus >= -1e-15 * psi);
                assert!((r.energy_plus + r.energy_minus - psi).abs() < 1e-14 * psi);
                let sigma = m.stress(e);
                let scale = sigma.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for (i, total) in sigma.iter().enumerate() {
                    let sum = r.stress_plus[i] + r.stress_minus[i];
                    assert!((sum - total).abs() < 1e-14 * scale);
                }
            }
        }
    }

    #[test]
    fn equibiaxial_tension_is_all_positive_and_compression_all_negative() {
        // ε = e I: tr ε = 2e and ε_dev = 0, both principal strains e, so Ψ⁺ = Ψ for e > 0
        // and Ψ⁺ = 0 for e < 0 with either split, exactly (no eigenvector round-off: the
        // spectral split takes ε itself when both eigenvalues are tensile).
        for lame in [Lame::Paper, Lame::PlaneStress] {
            let m = Material::new(9e9, 0.3, lame);
            for split in [Split::VolumetricDeviatoric, Split::Spectral] {
                for e in [1e-6, 1.3e-5, 1e-3] {
                    let r = split::response(split, m.lambda, m.mu, [e, e, 0.0]);
                    let psi = m.energy_density([e, e, 0.0]);
                    assert!((r.energy_plus - psi).abs() <= 1e-15 * psi, "{split:?}");
                    assert!(r.energy_minus.abs() <= 1e-15 * psi);
                    let c = split::response(split, m.lambda, m.mu, [-e, -e, 0.0]);
                    assert_eq!(c.energy_plus, 0.0, "{split:?}");
                    assert_eq!(c.stress_plus, [0.0; 3], "{split:?}");
                }
            }
        }
    }

    #[test]
    fn tangents_match_finite_differences_of_the_stress() {
        // Central differences of σ⁺ with a step of 1e-4 of the strain's size: both splits are
        // piecewise linear in ε away from their kinks (which these strains stay clear of by
        // more than the step, the near-equal pairs included: both eigenvalues share a
        // sign), and the spectral σ⁺ across zero is smooth with second derivatives of order
        // μ/|ε|, so the truncation error is O(step²·μ/|ε|) ≈ 1e-8 relative; round-off in the
        // difference quotient is 1e-16·σ/step ≈ 1e-12 relative. 1e-6 of max|D| is what the
        // issue asks and sits between the two.
        let m = Material::default();
        let d_full = split::isotropic_tangent(m.lambda, m.mu);
        for split in [Split::None, Split::VolumetricDeviatoric, Split::Spectral] {
            for e in STRAINS {
                let r = split::response(split, m.lambda, m.mu, e);
                let size = e.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let h = 1e-4 * size;
                for j in 0..3 {
                    // Column j of D is ∂σ/∂γ_j with γ = [ε11, ε22, 2ε12].
                    let mut plus = e;
                    let mut minus = e;
                    let step = if j == 2 { 0.5 * h } else { h };
                    plus[j] += step;
                    minus[j] -= step;
                    let sp = split::response(split, m.lambda, m.mu, plus).stress_plus;
                    let sm = split::response(split, m.lambda, m.mu, minus).stress_plus;
                    for i in 0..3 {
                        let fd = (sp[i] - sm[i]) / (2.0 * h);
                        let exact = r.tangent_plus[i][j];
                        assert!(
                            (fd - exact).abs() < 1e-6 * m.lambda.max(m.mu),
                            "{split:?} e = {e:?} D[{i}][{j}]: {exact} vs {fd}"
                        );
                    }
                }
                // D⁺ and D⁻ = D − D⁺ are positive semidefinite: the energy is convex.
                for t in [r.tangent_plus, minus_tangent(&d_full, &r.tangent_plus)] {
                    for v in [
                        [1.0, 0.0, 0.0],
                        [0.3, -1.0, 0.2],
                        [0.0, 0.0, 1.0],
                        [1.0, 1.0, -0.5],
                    ] {
                        let q: f64 = (0..3)
                            .map(|i| v[i] * (0..3).map(|j| t[i][j] * v[j]).sum::<f64>())
                            .sum();
                        assert!(q >= -1e-6 * m.lambda, "{split:?} {e:?}: {q}");
                    }
                }
            }
        }
    }

    fn minus_tangent(d: &[[f64; 3]; 3], plus: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut m = *d;
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] -= plus[i][j];
            }
        }
        m
    }

    #[test]
    fn stress_is_the_gradient_of_the_energy() {
        // Central differences of Ψ⁺ (quadratic on each side of the kinks, so exact up to
        // round-off 1e-16·Ψ/step ≈ 1e-12 relative): σ⁺ is its gradient, with the
        // engineering factor 2 on the shear.
        let m = Material::default();
        for split in [Split::VolumetricDeviatoric, Split::Spectral] {
            for e in STRAINS {
                let r = split::response(split, m.lambda, m.mu, e);
                let size = e.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let h = 1e-4 * size;
                let scale = r.stress_plus.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for j in 0..3 {
                    let mut plus = e;
                    let mut minus = e;
                    plus[j] += h;
                    minus[j] -= h;
                    let fd = (split::response(split, m.lambda, m.mu, plus).energy_plus
                        - split::response(split, m.lambda, m.mu, minus).energy_plus)
                        / (2.0 * h);
                    let exact = if j == 2 {
                        2.0 * r.stress_plus[2]
                    } else {
                        r.stress_plus[j]
                    };
                    assert!(
                        (fd - exact).abs() <= 1e-6 * scale,
                        "{split:?} e = {e:?} σ[{j}]: {exact} vs {fd}"
                    );
                }
            }
        }
    }

    #[test]
    fn energy_is_half_stress_times_strain() {
        let m = Material::default();
        let e = [1e-4, -3e-5, 2e-5];
        let s = m.stress(e);
        let half_sigma_eps = 0.5 * (s[0] * e[0] + s[1] * e[1] + 2.0 * s[2] * e[2]);
        assert!((m.energy_density(e) - half_sigma_eps).abs() < 1e-12 * half_sigma_eps);
    }
}
