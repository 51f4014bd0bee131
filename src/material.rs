//! Elastic and fracture constants (MODEL.md, Unknowns and energy).
//!
//! Lamé parameters are stored per metre of thickness (Pa); the floe's λ(x) = h(x)·λ and
//! μ(x) = h(x)·μ (eq. 8) in N/m. Strains are `[ε11, ε22, ε12]` (tensor shear component).

use serde::{Deserialize, Serialize};

/// The paper's constants (MODEL.md): E in Pa, ν, G in J/m², ℓ in m, η.
pub const PAPER_YOUNGS_MODULUS: f64 = 9e9;
pub const PAPER_POISSON_RATIO: f64 = 0.3;
pub const PAPER_TOUGHNESS: f64 = 10.0;
pub const PAPER_LENGTH_SCALE: f64 = 1.0;
pub const PAPER_RESIDUAL_STIFFNESS: f64 = 1e-6;
/// The density of sea ice, kg/m³ (used for the rigid-body inertia of free floes and the
/// masses of fragments).
pub const ICE_DENSITY: f64 = 917.0;

/// How the Lamé parameters follow from E and ν (MODEL.md, Unknowns and energy).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Lame {
    /// Paper eq. 8 literally (the plane-strain λ).
    Paper,
    /// λ replaced by 2λμ/(λ+2μ) = h·Eν/(1−ν²).
    PlaneStress,
}

/// Which energy density drives the phase field (MODEL.md, Unknowns and energy).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PsiForm {
    /// Ψ = ½σ:ε = ½λ tr(ε)² + μ ε:ε, consistent with eqs. 1 and 6.
    Consistent,
    /// Paper eq. 2 as printed: ½[λ tr(ε)² + μ tr(ε²)]; drives the phase field only.
    PaperLiteral,
}

/// The crack-surface energy of the phase field (MODEL.md, AT1), d = 1 − s, ℓ₀ = 2ℓ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FractureModel {
    /// G/2 ∫(d²/ℓ₀ + ℓ₀|∇d|²) = G∫((1−s)²/(4ℓ) + ℓ|∇s|²) (paper eq. 3): damage at any load.
    At2,
    /// (3G/8) ∫(d/ℓ₀ + ℓ₀|∇d|²) with 0 ≤ d ≤ 1: an elastic stage up to the onset
    /// h·Ψ = 3G/(16ℓ₀).
    At1,
}

/// How the toughness follows the thickness (MODEL.md, Toughness scaling).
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
    /// Which Ψ drives the phase field.
    pub psi: PsiForm,
    /// ρ, kg/m³.
    pub density: f64,
    /// The crack-surface energy: AT2 (the paper's) or AT1 (MODEL.md, AT1).
    pub model: FractureModel,
    /// How G varies with the thickness (MODEL.md, Toughness scaling).
    pub toughness_scaling: ToughnessScaling,
    /// h_ref of the thickness scaling, m.
    pub reference_thickness: f64,
}

impl Default for Material {
    /// The paper's ice (MODEL.md): E = 9e9 Pa, ν = 0.3 with eq. 8's λ, G = 10 J/m², ℓ = 1 m,
    /// η = 1e-6, Ψ = ½σ:ε.
    fn default() -> Self {
        Material::new(PAPER_YOUNGS_MODULUS, PAPER_POISSON_RATIO, Lame::Paper)
    }
}

impl Material {
    /// Ice of Young's modulus `youngs_modulus` (Pa) and Poisson ratio `poisson_ratio`, its λ
    /// taken as `lame` says, with the paper's fracture constants (G = 10 J/m², ℓ = 1 m,
    /// η = 1e-6, consistent Ψ); set the public fields to change those.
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

    /// The energy density that drives the phase field (`material.psi`), per metre of thickness.
    pub fn driving_density(&self, e: [f64; 3]) -> f64 {
        match self.psi {
            PsiForm::Consistent => self.energy_density(e),
            PsiForm::PaperLiteral => {
                let tr = e[0] + e[1];
                0.5 * (self.lambda * tr * tr
                    + self.mu * (e[0] * e[0] + e[1] * e[1] + 2.0 * e[2] * e[2]))
            }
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
    /// (9/16)·sqrt(E'G/(6ℓ)), N/m (MODEL.md, Reference values).
    pub fn homogeneous_peak_stress(&self) -> f64 {
        9.0 / 16.0 * (self.uniaxial_modulus() * self.toughness / (6.0 * self.length_scale)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_moduli_and_peaks() {
        // MODEL.md reference values, quoted to four digits.
        let paper = Material::default();
        assert!((paper.uniaxial_modulus() / 9.890e9 - 1.0).abs() < 1e-4);
        assert!((paper.homogeneous_peak_stress() / 72.22e3 - 1.0).abs() < 1e-4);
        let ps = Material::new(9e9, 0.3, Lame::PlaneStress);
        // Plane stress: E' = E exactly.
        assert!((ps.uniaxial_modulus() / 9.0e9 - 1.0).abs() < 1e-12);
        assert!((ps.homogeneous_peak_stress() / 68.89e3 - 1.0).abs() < 1e-4);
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
