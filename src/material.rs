//! Elastic and fracture constants (MODEL.md, Unknowns and energy).
//!
//! Lamé parameters are stored per metre of thickness (Pa); the floe's λ(x) = h(x)·λ and
//! μ(x) = h(x)·μ (eq. 8) in N/m. Strains are `[ε11, ε22, ε12]` (tensor shear component).

use crate::config::{Lame, MaterialConfig, PsiForm};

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
}

impl Material {
    /// The material a configuration describes.
    pub fn from_config(m: &MaterialConfig) -> Material {
        let (e, nu) = (m.youngs_modulus, m.poisson_ratio);
        let mu = e / (2.0 * (1.0 + nu));
        let lambda = match m.lame {
            Lame::Paper => e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            Lame::PlaneStress => e * nu / (1.0 - nu * nu),
        };
        Material {
            lambda,
            mu,
            toughness: m.toughness,
            length_scale: m.length_scale,
            residual_stiffness: m.residual_stiffness,
            psi: m.psi,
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
    use crate::config::MaterialConfig;

    #[test]
    fn reference_moduli_and_peaks() {
        // MODEL.md reference values, quoted to four digits.
        let paper = Material::from_config(&MaterialConfig::default());
        assert!((paper.uniaxial_modulus() / 9.890e9 - 1.0).abs() < 1e-4);
        assert!((paper.homogeneous_peak_stress() / 72.22e3 - 1.0).abs() < 1e-4);
        let ps = Material::from_config(&MaterialConfig {
            lame: Lame::PlaneStress,
            ..MaterialConfig::default()
        });
        // Plane stress: E' = E exactly.
        assert!((ps.uniaxial_modulus() / 9.0e9 - 1.0).abs() < 1e-12);
        assert!((ps.homogeneous_peak_stress() / 68.89e3 - 1.0).abs() < 1e-4);
    }

    #[test]
    fn energy_is_half_stress_times_strain() {
        let m = Material::from_config(&MaterialConfig::default());
        let e = [1e-4, -3e-5, 2e-5];
        let s = m.stress(e);
        let half_sigma_eps = 0.5 * (s[0] * e[0] + s[1] * e[1] + 2.0 * s[2] * e[2]);
        assert!((m.energy_density(e) - half_sigma_eps).abs() < 1e-12 * half_sigma_eps);
    }
}
