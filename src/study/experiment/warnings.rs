//! What a run warns about before it starts: cells too coarse for the length scale where a
//! crack can run, with what a crack then costs (docs/model.md), and thin-ice segments the mesh
//! cannot see.

use super::*;

/// The warning that the cells where a crack can run are coarser than the length scale ℓ,
/// with what a crack then costs (docs/model.md), or `None`.
pub(super) fn length_scale_warning(
    config: &Config,
    problem: &Problem,
    thickness: &ThicknessField,
) -> Option<String> {
    let material = &problem.material;
    let l = material.length_scale;
    let mass = config.solver.phase_mass;
    if config.mesh.kind == MeshKind::Structured {
        let h = problem.mesh.cell_size();
        if h <= l {
            return None;
        }
        let cost = match material.model {
            FractureModel::At2 => format!(
                "about {:.2} G per metre instead of G",
                discrete_crack_cost(h, l, mass)
            ),
            FractureModel::At1 => "more than G per metre (AT1; not quantified)".to_string(),
        };
        return Some(format!(
            "cell size {h} m exceeds the phase-field length scale {l} m: the crack band is \
             under-resolved and a crack costs {cost} \
             (MODEL.md); refine mesh.nx and mesh.ny for converged crack energies"
        ));
    }
    // Where the crack can run: the thin-ice bands, or the whole floe without them.
    let h = band_cell_size(&problem.mesh, thickness).unwrap_or_else(|| problem.mesh.cell_size());
    if h <= l {
        return None;
    }
    let cost = match material.model {
        FractureModel::At2 => format!("about {:.2} G", discrete_crack_cost(h, l, mass)),
        FractureModel::At1 => "more than G (AT1; not quantified)".to_string(),
    };
    let hint = match config.mesh.kind {
        MeshKind::Gmsh => "mesh the file finer where the crack runs".to_string(),
        _ => format!(
            "lower mesh.fine_cell_size (now {} m) towards ℓ",
            config.fine_cell_size()
        ),
    };
    Some(format!(
        "cells of {h:.3} m where the crack can run exceed the phase-field length scale {l} m: \
         the crack band is under-resolved and a crack costs {cost} per metre there \
         instead of G (MODEL.md); {hint} for converged crack energies"
    ))
}

/// A triangle's centroid and cell size (the larger side of its bounding box, the measure
/// [`Mesh::cell_size`] uses), m.
pub(super) fn centroid_and_size(mesh: &Mesh, t: &[usize; 3]) -> ([f64; 2], f64) {
    let p = t.map(|n| mesh.nodes()[n]);
    let c = [
        (p[0][0] + p[1][0] + p[2][0]) / 3.0,
        (p[0][1] + p[1][1] + p[2][1]) / 3.0,
    ];
    let size = (0..3).fold(0.0f64, |h, i| {
        let (a, b) = (p[i], p[(i + 1) % 3]);
        h.max((a[0] - b[0]).abs()).max((a[1] - b[1]).abs())
    });
    (c, size)
}

/// The largest cell (side of a triangle's bounding box, m) within the thin-ice bands (|d| ≤
/// d_m of a segment), or `None` without segments.
pub fn band_cell_size(mesh: &Mesh, field: &ThicknessField) -> Option<f64> {
    if field.segments.is_empty() {
        return None;
    }
    let mut cell: f64 = 0.0;
    for t in mesh.triangles() {
        let (c, size) = centroid_and_size(mesh, t);
        if field
            .segments
            .iter()
            .any(|s| s.distance(c) <= field.mollifier_width)
        {
            cell = cell.max(size);
        }
    }
    (cell > 0.0).then_some(cell)
}

/// The discrete AT2 cost of a straight crack per metre, in units of G, on P1 elements of size
/// `h` (docs/model.md, Reference values; AT1's profile differs and is not covered): away from the crack d = 1 − s solves the three-point
/// recurrence a(d_{k−1} + d_{k+1}) + b d_k = 0 of the 1D energy, so d_k = r^k and the cost is
/// b + 2ar; 1.233 at 5 m cells with ℓ = 1 m and the consistent mass, 1.601 lumped.
pub fn discrete_crack_cost(h: f64, l: f64, mass: crate::problem::PhaseMass) -> f64 {
    let (a, b) = match mass {
        crate::problem::PhaseMass::Consistent => {
            (-l / h + h / (24.0 * l), 2.0 * l / h + h / (6.0 * l))
        }
        crate::problem::PhaseMass::Lumped => (-l / h, 2.0 * l / h + h / (4.0 * l)),
    };
    let q = -b / a;
    let r = if q > 0.0 {
        (q - (q * q - 4.0).sqrt()) / 2.0
    } else {
        (q + (q * q - 4.0).sqrt()) / 2.0
    };
    b + 2.0 * a * r
}

/// The resolution guard: a warning for every thin-ice segment whose band is not resolved by
/// at least two cells across its full-depth core (width 2 d_m) on `mesh`, with the numbers
/// and what to set. The cell size there is the largest side of the bounding box of a
/// triangle whose centroid lies in the core.
pub fn resolution_warnings(mesh: &Mesh, field: &ThicknessField, config: &Config) -> Vec<String> {
    let dm = field.mollifier_width;
    let mut warnings = Vec::new();
    for (k, seg) in field.segments.iter().enumerate() {
        let mut cell: f64 = 0.0;
        let mut touched = false;
        for t in mesh.triangles() {
            let (c, size) = centroid_and_size(mesh, t);
            if seg.distance(c) <= dm.max(0.5 * size) {
                touched = true;
                cell = cell.max(size);
            }
        }
        if touched && cell > dm {
            let hint = match config.mesh.kind {
                MeshKind::Structured => format!(
                    "set mesh.kind = \"delaunay\" (cells of mesh.fine_cell_size = {} m there by default) or refine mesh.nx and mesh.ny to cells of at most {dm} m",
                    0.5 * dm
                ),
                MeshKind::Gmsh => {
                    format!("mesh the file with cells of at most {dm} m along the thin ice")
                }
                MeshKind::Delaunay => format!("set mesh.fine_cell_size to at most {dm} m"),
            };
            warnings.push(format!(
                "thin-ice segment {k} is under-resolved: its full-depth band is {} m wide but the cells there are {cell} m, fewer than two across, so the thin ice may be invisible to the critical load; {hint}",
                2.0 * dm
            ));
        }
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::PhaseMass;

    #[test]
    fn discrete_crack_costs_are_the_model_values() {
        // docs/model.md: 1.233 G, 1.063 G, 1.010 G at 5, 2.5, 1 m cells (consistent), 1.601 G at
        // 5 m lumped; quoted to four digits.
        for (h, cost) in [(5.0, 1.233), (2.5, 1.063), (1.0, 1.010)] {
            assert!((discrete_crack_cost(h, 1.0, PhaseMass::Consistent) - cost).abs() < 5e-4);
        }
        assert!((discrete_crack_cost(5.0, 1.0, PhaseMass::Lumped) - 1.601).abs() < 5e-4);
    }
}
