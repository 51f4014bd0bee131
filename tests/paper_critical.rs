//! The uniform floe's critical load on the paper's 200 × 200 mesh: 60 kN/m with the
//! consistent energy density, and 75 kN/m with the paper's eq. 2 as printed driving the phase
//! field (docs/model.md; the authors' FEniCS implementation gives 60 kN/m). The ramp's 5 kN/m
//! steps make these exact values, not approximations.

use floecrack::io::config::{Config, PsiForm};
use floecrack::study::experiment::Floe;

fn critical_load(psi: PsiForm) -> Option<f64> {
    let mut c = Config::default();
    c.material.psi = psi;
    // The critical load only: the settled crack after it would not change it.
    c.fracture.settle = false;
    c.resolve();
    let mut floe = Floe::new(&c).expect("set-up");
    floe.run(|_, _| {}).expect("run").critical_load
}

#[test]
fn the_uniform_floe_breaks_at_the_reference_loads() {
    assert_eq!(critical_load(PsiForm::Consistent), Some(60e3));
    assert_eq!(critical_load(PsiForm::PaperLiteral), Some(75e3));
}
