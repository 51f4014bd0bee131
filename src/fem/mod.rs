//! P1 triangle elements: geometry, the quadrature rule, and the per-element integrals of the
//! thickness that every iteration reuses.
//!
//! With P1 s and P1 (or sampled) h, the elasticity weight ∫(s²+η)h and the phase-field
//! reaction ∫Ψ s w are cubic on each triangle. Both are written through the h-weighted mass
//! matrix M^h_ij = ∫ h N_i N_j, integrated once per run with a degree-4 rule, so that
//! ∫(s²+η)h = sᵀM^h s + η∫h exactly for nodal h (MODEL.md, Discretisation).

pub mod dofs;
pub mod kernels;

use crate::mesh::Mesh;
use crate::problem::{Problem, ProblemError};
use crate::thickness::{Sampling, Thickness};

/// Dunavant's degree-4 rule on the reference triangle: barycentric points and weights that
/// sum to 1 (multiply by the area).
pub const QUADRATURE: [([f64; 3], f64); 6] = [
    (
        [
            0.108_103_018_168_070,
            0.445_948_490_915_965,
            0.445_948_490_915_965,
        ],
        0.223_381_589_678_011,
    ),
    (
        [
            0.445_948_490_915_965,
            0.108_103_018_168_070,
            0.445_948_490_915_965,
        ],
        0.223_381_589_678_011,
    ),
    (
        [
            0.445_948_490_915_965,
            0.445_948_490_915_965,
            0.108_103_018_168_070,
        ],
        0.223_381_589_678_011,
    ),
    (
        [
            0.816_847_572_980_459,
            0.091_576_213_509_771,
            0.091_576_213_509_771,
        ],
        0.109_951_743_655_322,
    ),
    (
        [
            0.091_576_213_509_771,
            0.816_847_572_980_459,
            0.091_576_213_509_771,
        ],
        0.109_951_743_655_322,
    ),
    (
        [
            0.091_576_213_509_771,
            0.091_576_213_509_771,
            0.816_847_572_980_459,
        ],
        0.109_951_743_655_322,
    ),
];

/// Index of the pair (i, j) of a symmetric 3 × 3 matrix stored as [00, 11, 22, 01, 02, 12].
pub const fn sym3(i: usize, j: usize) -> usize {
    match (i, j) {
        (0, 0) => 0,
        (1, 1) => 1,
        (2, 2) => 2,
        (0, 1) | (1, 0) => 3,
        (0, 2) | (2, 0) => 4,
        _ => 5,
    }
}

/// A problem with its per-element data: what the solver and the post-processing share.
#[derive(Debug, Clone)]
pub struct Discretisation {
    pub problem: Problem,
    pub elements: Elements,
}

impl Discretisation {
    /// Validates `problem` and computes its per-element data.
    pub fn new(problem: Problem) -> Result<Discretisation, ProblemError> {
        problem.validate()?;
        let elements = Elements::new(&problem.mesh, &problem.thickness);
        Ok(Discretisation { problem, elements })
    }
}

/// Per-element data fixed for a run.
#[derive(Debug, Clone)]
pub struct Elements {
    /// Area of each triangle, m².
    pub area: Vec<f64>,
    /// Gradients of the three barycentric basis functions, 1/m.
    pub grad: Vec<[[f64; 2]; 3]>,
    /// M^h_ij = ∫ h N_i N_j, stored as [00, 11, 22, 01, 02, 12], m³.
    pub thickness_mass: Vec<[f64; 6]>,
    /// ∫ h, m³.
    pub thickness_integral: Vec<f64>,
    /// The thickness at the nodes, m (what the output shows).
    pub nodal_thickness: Vec<f64>,
    /// Whether the floor h_min was active at any sampling point.
    pub floor_active: bool,
}

impl Elements {
    /// Geometry and thickness integrals of every triangle of `mesh`. Nodal values must have
    /// one entry per node (the problem checks that).
    pub fn new(mesh: &Mesh, thickness: &Thickness) -> Elements {
        let n = mesh.triangles().len();
        let mut area = Vec::with_capacity(n);
        let mut grad = Vec::with_capacity(n);
        let mut thickness_mass = Vec::with_capacity(n);
        let mut thickness_integral = Vec::with_capacity(n);
        let mut floor_active = false;
        let (field, sampling) = match thickness {
            Thickness::Field { field, sampling } => (Some(field), *sampling),
            Thickness::Nodal(_) => (None, Sampling::Nodal),
        };
        let nodal_thickness: Vec<f64> = match thickness {
            Thickness::Nodal(values) => values.clone(),
            Thickness::Field { field, .. } => mesh
                .nodes()
                .iter()
                .map(|&x| {
                    let h = field.unfloored(x);
                    if sampling == Sampling::Nodal && h < field.floor {
                        floor_active = true;
                    }
                    h.max(field.floor)
                })
                .collect(),
        };
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let p = nodes.map(|k| mesh.nodes()[k]);
            let a = mesh.triangle_area(t);
            let inv2a = 1.0 / (2.0 * a);
            let g = [
                [(p[1][1] - p[2][1]) * inv2a, (p[2][0] - p[1][0]) * inv2a],
                [(p[2][1] - p[0][1]) * inv2a, (p[0][0] - p[2][0]) * inv2a],
                [(p[0][1] - p[1][1]) * inv2a, (p[1][0] - p[0][0]) * inv2a],
            ];
            let mut mh = [0.0; 6];
            let mut hint = 0.0;
            for (bary, w) in QUADRATURE {
                let h = match (sampling, field) {
                    (Sampling::Quadrature, Some(field)) => {
                        let x = [
                            bary[0] * p[0][0] + bary[1] * p[1][0] + bary[2] * p[2][0],
                            bary[0] * p[0][1] + bary[1] * p[1][1] + bary[2] * p[2][1],
                        ];
                        let raw = field.unfloored(x);
                        if raw < field.floor {
                            floor_active = true;
                        }
                        raw.max(field.floor)
                    }
                    _ => (0..3).map(|i| bary[i] * nodal_thickness[nodes[i]]).sum(),
                };
                let wh = w * a * h;
                hint += wh;
                for i in 0..3 {
                    for j in i..3 {
                        mh[sym3(i, j)] += wh * bary[i] * bary[j];
                    }
                }
            }
            area.push(a);
            grad.push(g);
            thickness_mass.push(mh);
            thickness_integral.push(hint);
        }
        Elements {
            area,
            grad,
            thickness_mass,
            thickness_integral,
            nodal_thickness,
            floor_active,
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.area.len()
    }

    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.area.is_empty()
    }

    /// The strain `[ε11, ε22, ε12]` of element `t` for the nodal displacements `u`
    /// (interleaved, u1 then u2 per node).
    pub fn strain(&self, t: usize, nodes: [usize; 3], u: &[f64]) -> [f64; 3] {
        let g = &self.grad[t];
        let mut e = [0.0; 3];
        for i in 0..3 {
            let (ux, uy) = (u[2 * nodes[i]], u[2 * nodes[i] + 1]);
            e[0] += g[i][0] * ux;
            e[1] += g[i][1] * uy;
            e[2] += 0.5 * (g[i][1] * ux + g[i][0] * uy);
        }
        e
    }

    /// ∫ (s² + η) h over element `t` for the nodal phase values `s`.
    pub fn degraded_thickness(&self, t: usize, s: [f64; 3], eta: f64) -> f64 {
        let m = &self.thickness_mass[t];
        s[0] * s[0] * m[0]
            + s[1] * s[1] * m[1]
            + s[2] * s[2] * m[2]
            + 2.0 * (s[0] * s[1] * m[3] + s[0] * s[2] * m[4] + s[1] * s[2] * m[5])
            + eta * self.thickness_integral[t]
    }
}

/// The six displacement dofs of a triangle: (u1, u2) of each node, dof 2·node + component.
#[inline]
pub fn elasticity_dofs(nodes: &[usize; 3]) -> [usize; 6] {
    [
        2 * nodes[0],
        2 * nodes[0] + 1,
        2 * nodes[1],
        2 * nodes[1] + 1,
        2 * nodes[2],
        2 * nodes[2] + 1,
    ]
}

/// The P1 elasticity matrix of a triangle for unit weight: entry ((i,a),(j,b)) is
/// λ g_i[a] g_j[b] + μ (δ_ab g_i·g_j + g_i[b] g_j[a]); multiply by ∫(s²+η)h.
/// Local dof 2i + a is component a of node i.
#[inline]
pub fn unit_stiffness(g: &[[f64; 2]; 3], lambda: f64, mu: f64) -> [[f64; 6]; 6] {
    let mut k = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            let dot = g[i][0] * g[j][0] + g[i][1] * g[j][1];
            for a in 0..2 {
                for b in 0..2 {
                    let delta = if a == b { dot } else { 0.0 };
                    k[2 * i + a][2 * j + b] =
                        lambda * g[i][a] * g[j][b] + mu * (delta + g[i][b] * g[j][a]);
                }
            }
        }
    }
    k
}

/// Consistent nodal loads of a body force `f(x)` (N/m² of floe), integrated with the
/// degree-4 rule: entry 2n + a is ∫ f_a N_n.
pub fn body_force_loads(mesh: &Mesh, f: impl Fn([f64; 2]) -> [f64; 2]) -> Vec<f64> {
    let mut loads = vec![0.0; 2 * mesh.node_count()];
    for (t, nodes) in mesh.triangles().iter().enumerate() {
        let p = nodes.map(|k| mesh.nodes()[k]);
        let a = mesh.triangle_area(t);
        for (bary, w) in QUADRATURE {
            let x = [
                bary[0] * p[0][0] + bary[1] * p[1][0] + bary[2] * p[2][0],
                bary[0] * p[0][1] + bary[1] * p[1][1] + bary[2] * p[2][1],
            ];
            let fx = f(x);
            for i in 0..3 {
                loads[2 * nodes[i]] += w * a * bary[i] * fx[0];
                loads[2 * nodes[i] + 1] += w * a * bary[i] * fx[1];
            }
        }
    }
    loads
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Diagonal;
    use crate::thickness::ThicknessField;

    #[test]
    fn quadrature_is_exact_for_quartics() {
        // ∫ λ1^a λ2^b λ3^c = 2|T| a! b! c! / (a+b+c+2)!; with |T| = 1 and weights summing to 1.
        let fact = |n: u32| (1..=n).product::<u32>() as f64;
        for (a, b, c) in [
            (0, 0, 0),
            (1, 0, 0),
            (2, 1, 0),
            (1, 1, 1),
            (3, 1, 0),
            (2, 2, 0),
            (2, 1, 1),
            (4, 0, 0),
        ] {
            let q: f64 = QUADRATURE
                .iter()
                .map(|(l, w)| w * l[0].powi(a) * l[1].powi(b) * l[2].powi(c))
                .sum();
            let exact = 2.0 * fact(a as u32) * fact(b as u32) * fact(c as u32)
                / fact(a as u32 + b as u32 + c as u32 + 2);
            // The rule's weights and points are given to 15 digits.
            assert!((q - exact).abs() < 1e-14, "{a}{b}{c}: {q} vs {exact}");
        }
    }

    #[test]
    fn thickness_mass_integrates_nodal_thickness_exactly() {
        let mesh = Mesh::rectangle(2.0, 1.0, 2, 1, Diagonal::Right);
        let mut field = ThicknessField::uniform(1.0);
        field.segments.push(crate::thickness::Segment::from_center(
            [0.0, 0.0],
            0.0,
            0.1,
            0.5,
        ));
        field.mollifier_width = 0.0;
        field.mollifier_spread = 0.5;
        let el = Elements::new(&mesh, &Thickness::nodal_field(field));
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let h = nodes.map(|n| el.nodal_thickness[n]);
            // Closed forms for P1 h: ∫ h = |T|/3 Σ h_k, and the row sums
            // Σ_j ∫ h N_i N_j = ∫ h N_i = |T|/12 (Σ h_k + h_i).
            let a = el.area[t];
            assert!((el.thickness_integral[t] - a / 3.0 * h.iter().sum::<f64>()).abs() < 1e-14);
            for i in 0..3 {
                let row: f64 = (0..3).map(|j| el.thickness_mass[t][sym3(i, j)]).sum();
                let exact = a / 12.0 * (h.iter().sum::<f64>() + h[i]);
                assert!((row - exact).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn stiffness_annihilates_rigid_motions() {
        let g = [[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
        let k = unit_stiffness(&g, 2.0, 3.0);
        let nodes = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        let modes: [[f64; 6]; 3] = [
            [1.0, 0.0, 1.0, 0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0, 1.0, 0.0, 1.0],
            [
                -nodes[0][1],
                nodes[0][0],
                -nodes[1][1],
                nodes[1][0],
                -nodes[2][1],
                nodes[2][0],
            ],
        ];
        for m in modes {
            for row in &k {
                let r: f64 = row.iter().zip(&m).map(|(a, b)| a * b).sum();
                assert!(r.abs() < 1e-13);
            }
        }
    }
}
