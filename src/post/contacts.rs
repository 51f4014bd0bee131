//! What a discrete-element model reads from a loaded floe besides its pieces: the
//! floe-average stress of the applied forces (the stress the DEM's own fracture criteria use,
//! `DEM.md`), and where the phase field is damaged (the zones of broken triangles, each with
//! the load nearest to it), which tells a floe crushed at a contact from one that holds.
//!
//! Entry points: [`floe_stress`] on a problem, [`damage_zones`] on a phase field.

use crate::fem::Elements;
use crate::mesh::Mesh;
use crate::problem::{Load, Problem, ProblemError};
use serde::Serialize;

/// The floe-average stress of a set of forces, σ = 1/(2Ah) Σ (r ⊗ F + F ⊗ r) with r from the
/// floe's area centroid to each force's point and A h = ∫ h dA (Pa): both SubZero codes'
/// stress, before any accumulation in time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FloeStress {
    /// Pa.
    pub xx: f64,
    /// Pa.
    pub yy: f64,
    /// Pa.
    pub xy: f64,
    /// The larger principal value σ1 (the most tensile), Pa.
    pub major: f64,
    /// The smaller principal value σ2 (the most compressive), Pa.
    pub minor: f64,
    /// The direction of σ1's axis, degrees in [0, 180) counter-clockwise from the x axis
    /// (σ2's axis is normal to it).
    pub major_axis_deg: f64,
}

impl FloeStress {
    /// The stress of the symmetric tensor (xx, yy, xy), Pa, with its principal values and axes.
    pub fn new(xx: f64, yy: f64, xy: f64) -> FloeStress {
        let mean = 0.5 * (xx + yy);
        let radius = (0.5 * (xx - yy)).hypot(xy);
        let angle = 0.5 * (2.0 * xy).atan2(xx - yy);
        FloeStress {
            xx,
            yy,
            xy,
            major: mean + radius,
            minor: mean - radius,
            major_axis_deg: angle.to_degrees().rem_euclid(180.0),
        }
    }

    /// The angle between a line at `orientation_deg` (from the x axis) and σ1's axis,
    /// degrees in [0, 90]: 90 for a crack normal to the most tensile stress (opening against
    /// it, as a Brazilian disc's splits along its loading diameter), 0 for one along it.
    pub fn angle_to_major_deg(&self, orientation_deg: f64) -> f64 {
        let d = (orientation_deg - self.major_axis_deg).rem_euclid(180.0);
        d.min(180.0 - d)
    }
}

/// A force (N) and the point it acts at (m): `(point, force)`.
pub type PointForce = ([f64; 2], [f64; 2]);

/// The points and forces of the problem's loads at load factor 1 (N at m): a point load at
/// its given point (the DEM's contact point, not the boundary arc it is spread over), a nodal
/// force at its node, and edge tractions and pressures as their consistent nodal forces.
pub fn load_points(problem: &Problem) -> Result<Vec<PointForce>, ProblemError> {
    let mut points = Vec::new();
    let mut distributed = Vec::new();
    for load in &problem.loads {
        match load {
            Load::Point { at, force, .. } => points.push((*at, *force)),
            Load::Nodal { node, force } => points.push((problem.mesh.nodes()[*node], *force)),
            Load::Traction { .. } | Load::Pressure { .. } => distributed.push(load.clone()),
        }
    }
    if !distributed.is_empty() {
        let mut edges = problem.clone();
        edges.loads = distributed;
        let f = edges.nodal_loads()?;
        for (n, x) in problem.mesh.nodes().iter().enumerate() {
            let force = [f[2 * n], f[2 * n + 1]];
            if force != [0.0, 0.0] {
                points.push((*x, force));
            }
        }
    }
    Ok(points)
}

/// The area centroid of the mesh, m.
fn centroid(mesh: &Mesh) -> [f64; 2] {
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for (t, tri) in mesh.triangles().iter().enumerate() {
        let area = mesh.triangle_area(t);
        let p = tri.map(|n| mesh.nodes()[n]);
        a += area;
        cx += area * (p[0][0] + p[1][0] + p[2][0]) / 3.0;
        cy += area * (p[0][1] + p[1][1] + p[2][1]) / 3.0;
    }
    [cx / a, cy / a]
}

/// The floe-average stress ([`FloeStress`]) of the problem's loads at load factor 1, with
/// the thickness integrals of `elements`.
pub fn floe_stress(problem: &Problem, elements: &Elements) -> Result<FloeStress, ProblemError> {
    let c = centroid(&problem.mesh);
    let volume: f64 = elements.thickness_integral.iter().sum();
    let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
    for (p, f) in load_points(problem)? {
        let r = [p[0] - c[0], p[1] - c[1]];
        xx += r[0] * f[0];
        yy += r[1] * f[1];
        xy += 0.5 * (r[0] * f[1] + r[1] * f[0]);
    }
    Ok(FloeStress::new(xx / volume, yy / volume, xy / volume))
}

/// One edge-connected set of broken triangles (smallest nodal s below the threshold).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamageZone {
    /// m².
    pub area: f64,
    /// The centroid of its area, m.
    pub centroid: [f64; 2],
    /// The index of the load point nearest to the zone's triangles ([`load_points`]' order:
    /// a split's contact rows), if any.
    pub nearest_load: Option<usize>,
    /// The distance from that point to the nearest triangle centroid of the zone, m.
    pub distance: f64,
}

/// The damaged zones of `s` on `mesh` (triangles whose smallest nodal s is below
/// `threshold`, joined across shared edges), largest first, each with the nearest of
/// `points` (m).
pub fn damage_zones(
    mesh: &Mesh,
    s: &[f64],
    threshold: f64,
    points: &[[f64; 2]],
) -> Vec<DamageZone> {
    let triangles = mesh.triangles();
    let broken: Vec<bool> = triangles
        .iter()
        .map(|t| t.iter().any(|&n| s[n] < threshold))
        .collect();
    let neighbours = &mesh.topology().neighbours;
    let mut seen = vec![false; triangles.len()];
    let mut zones = Vec::new();
    for start in 0..triangles.len() {
        if !broken[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start];
        let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
        let mut nearest: Option<(usize, f64)> = None;
        while let Some(t) = stack.pop() {
            let a = mesh.triangle_area(t);
            let p = triangles[t].map(|n| mesh.nodes()[n]);
            let x = [
                (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                (p[0][1] + p[1][1] + p[2][1]) / 3.0,
            ];
            area += a;
            cx += a * x[0];
            cy += a * x[1];
            for (k, q) in points.iter().enumerate() {
                let d = (q[0] - x[0]).hypot(q[1] - x[1]);
                if nearest.is_none_or(|(_, best)| d < best) {
                    nearest = Some((k, d));
                }
            }
            for next in neighbours[t].iter().flatten() {
                if broken[*next] && !seen[*next] {
                    seen[*next] = true;
                    stack.push(*next);
                }
            }
        }
        zones.push(DamageZone {
            area,
            centroid: [cx / area, cy / area],
            nearest_load: nearest.map(|(k, _)| k),
            distance: nearest.map_or(f64::NAN, |(_, d)| d),
        });
    }
    zones.sort_by(|a, b| b.area.total_cmp(&a.area));
    zones
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_values_and_axes_of_known_tensors() {
        // Uniaxial compression along y: σ1 = 0 along x, σ2 = −1 along y.
        let s = FloeStress::new(0.0, -1.0, 0.0);
        assert_eq!((s.major, s.minor, s.major_axis_deg), (0.0, -1.0, 0.0));
        // A crack along y (90°) is normal to σ1's axis.
        assert_eq!(s.angle_to_major_deg(90.0), 90.0);
        // Pure shear xy = τ: principal values ±τ, σ1's axis at 45°; exact in binary.
        let s = FloeStress::new(0.0, 0.0, 2.0);
        assert_eq!((s.major, s.minor), (2.0, -2.0));
        assert!((s.major_axis_deg - 45.0).abs() < 1e-12);
        assert!((s.angle_to_major_deg(170.0) - 55.0).abs() < 1e-12);
    }
}
