//! The energies of the solver's state (docs/model.md, eq. 3) and the measures a stop test asks
//! for: the total potential, the range of s, max|u| less a free floe's rigid motion.

use super::{SolverError, Staggered};
use crate::post;
use crate::problem::Support;

impl Staggered {
    /// Fails when the state's energies are not finite: the half-steps check their solutions,
    /// but finite displacements can still square to an infinite energy density (a
    /// displacement of 1e200 m), or a huge ℓ times a zero gradient can make the surface
    /// energy NaN; such a state is a numerical failure, not a result.
    pub(super) fn check_finite(&self) -> Result<(), SolverError> {
        if !self.driving.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NotFiniteEnergy("driving energy density"));
        }
        if !self.elastic_energy().is_finite() {
            return Err(SolverError::NotFiniteEnergy("elastic energy"));
        }
        if !self.surface_energy().is_finite() {
            return Err(SolverError::NotFiniteEnergy("surface energy"));
        }
        Ok(())
    }

    /// The elastic energy the displacement half-step minimises ([`post::elastic_energy`]), J.
    pub fn elastic_energy(&self) -> f64 {
        post::elastic_energy(&self.discretisation, &self.state)
    }

    /// G ∫ ((1−s)²/(4ℓ) + ℓ|∇s|²) dx, J, with the same mass integration as the phase-field
    /// matrix.
    pub fn surface_energy(&self) -> f64 {
        post::surface_energy(&self.discretisation, &self.state)
    }

    /// The work of the nodal loads, Σ f·u, J.
    pub fn external_work(&self) -> f64 {
        post::external_work(&self.loads, &self.state.u)
    }

    /// The total potential Π = E(u, s) − ∫ t·u ds, J (docs/model.md, Staggered minimisation).
    pub fn total_potential(&self) -> f64 {
        self.elastic_energy() + self.surface_energy() - self.external_work()
    }

    /// min s, max s.
    pub fn phase_range(&self) -> (f64, f64) {
        self.state.phase_range()
    }

    /// max over nodes of the displacement's vector norm, m; for a free floe, of the
    /// displacement less its best-fitting rigid motion ([`post::rigid_fit`]), so that a floe
    /// that drifts or turns as a whole is not taken for a broken one.
    pub fn max_displacement(&self) -> f64 {
        match self.problem().support {
            Support::Held => self.state.max_displacement(),
            Support::Free => {
                let rigid = post::rigid_fit(&self.discretisation, &self.state);
                let nodes = self.mesh().nodes();
                self.state
                    .u
                    .chunks_exact(2)
                    .zip(nodes)
                    .map(|(u, x)| {
                        let r = rigid.at(*x);
                        (u[0] - r[0]).hypot(u[1] - r[1])
                    })
                    .fold(0.0, f64::max)
            }
        }
    }

    /// The driving density of the last phase-field solve, per element, per metre of thickness.
    pub fn driving_density(&self) -> &[f64] {
        &self.driving
    }
}
