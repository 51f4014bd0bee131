//! The two half-steps of Algorithm 1 on the solver's state: (a) the displacement for the
//! current phase field ([`Staggered::solve_displacement`]), (b) the phase field for the
//! current displacement ([`Staggered::solve_phase`]), with the hybrid split's reset.

use super::{SolverError, Staggered, phase};

impl Staggered {
    /// Half-step (a): minimises over u for the current s (eq. 6).
    pub fn solve_displacement(&mut self) -> Result<(), SolverError> {
        let problem = &self.discretisation.problem;
        self.elasticity.solve(
            &problem.mesh,
            &self.discretisation.elements,
            &problem.material,
            &self.state.s,
            &self.loads,
            &mut self.state.u,
            self.linear_tolerance,
            &mut self.timings,
        )
    }

    /// Half-step (b): minimises over s for the current u (eq. 7); with the hybrid split,
    /// then resets s to 1 where compression dominates (the hybrid reset, docs/model.md).
    pub fn solve_phase(&mut self) -> Result<(), SolverError> {
        let problem = &self.discretisation.problem;
        self.phase.solve(
            &problem.mesh,
            &self.discretisation.elements,
            &problem.material,
            &self.state.u,
            &mut self.state.s,
            &mut self.driving,
            phase::Committed {
                history: (!self.history.is_empty()).then_some(&self.history[..]),
                upper: (!self.committed_phase.is_empty()).then_some(&self.committed_phase[..]),
            },
            self.linear_tolerance,
            &mut self.timings,
        )?;
        if problem.material.hybrid_reset() {
            self.hybrid_reset();
        }
        Ok(())
    }

    /// The hybrid split's constraint Ψ⁺ < Ψ⁻ ⇒ s = 1 (Ambati, Gerasimov & De Lorenzis 2015;
    /// docs/model.md, Tension–compression split), made nodal: a free node is reset to s = 1 when
    /// Ψ⁺ < Ψ⁻ on every element around it, so that damage stays possible wherever any
    /// element next to the node is tension-dominated; with the bound of
    /// `irreversibility = "bound"`, to the committed s instead (a crack that is pressed
    /// shut does not heal).
    fn hybrid_reset(&mut self) {
        let problem = &self.discretisation.problem;
        let (mesh, elements, material) = (
            &problem.mesh,
            &self.discretisation.elements,
            &problem.material,
        );
        self.compression_dominated
            .iter_mut()
            .for_each(|c| *c = true);
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let r = material.split_response(elements.strain(t, *nodes, &self.state.u));
            if r.energy_plus >= r.energy_minus {
                for &n in nodes {
                    self.compression_dominated[n] = false;
                }
            }
        }
        let dofs = self.phase.dofs();
        for (n, &reset) in self.compression_dominated.iter().enumerate() {
            if reset && !dofs.is_fixed(n) {
                // With `irreversibility = "bound"` a reset never heals below the bound.
                self.state.s[n] = self.committed_phase.get(n).map_or(1.0, |b| b.min(1.0));
            }
        }
        self.phase.warm_start(&self.state.s);
    }
}
