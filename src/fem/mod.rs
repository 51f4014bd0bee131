//! P1 triangle elements: geometry, the quadrature rule, and the per-element integrals of the
//! thickness that every iteration reuses.
//!
//! With P1 s and P1 (or sampled) h, the elasticity weight ∫(s²+η)h and the phase-field
//! reaction ∫Ψ s w are cubic on each triangle. Both are written through the h-weighted mass
//! matrix M^h_ij = ∫ h N_i N_j, integrated once per run with a degree-4 rule, so that
//! ∫(s²+η)h = sᵀM^h s + η∫h exactly for nodal h (docs/model.md, Discretisation).
//!
//! Entry point: [`Discretisation`] (the elements of a problem, with [`kernels`] for the
//! element matrices and [`dofs`] for numbering, scatter and the caches an ensemble shares).

pub mod dofs;
pub mod kernels;

use crate::mesh::Mesh;
use crate::physics::thickness::{Sampling, Thickness};
use crate::problem::{Problem, ProblemError};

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
    /// The problem, validated.
    pub problem: Problem,
    /// Its per-element geometry and thickness integrals.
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
/// `λ g_i[a] g_j[b] + μ (δ_ab g_i·g_j + g_i[b] g_j[a])`; multiply by ∫(s²+η)h.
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
    use crate::physics::thickness::ThicknessField;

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
        field
            .segments
            .push(crate::physics::thickness::Segment::from_center(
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

    /// ∫_T λ1^a λ2^b λ3^c = 2|T| a! b! c! / (a+b+c+2)!, the exponents given as counts.
    fn monomial_integral(area: f64, exponents: [u32; 3]) -> f64 {
        let fact = |n: u32| (1..=n).product::<u32>() as f64;
        let degree: u32 = exponents.iter().sum();
        2.0 * area * exponents.iter().map(|&e| fact(e)).product::<f64>() / fact(degree + 2)
    }

    /// ∫_T λ_i λ_j λ_k by the closed form.
    fn cubic_integral(area: f64, ijk: [usize; 3]) -> f64 {
        let mut exponents = [0; 3];
        for n in ijk {
            exponents[n] += 1;
        }
        monomial_integral(area, exponents)
    }

    /// The elements of `mesh` with `field` sampled at the nodes and at the quadrature points.
    fn both_samplings(mesh: &Mesh, field: &ThicknessField) -> (Elements, Elements) {
        let with = |sampling| {
            Elements::new(
                mesh,
                &Thickness::Field {
                    field: field.clone(),
                    sampling,
                },
            )
        };
        (with(Sampling::Nodal), with(Sampling::Quadrature))
    }

    /// Three non-uniform, non-right triangles (counter-clockwise) and a thickness that varies
    /// from node to node: a Gaussian dip of 0.8 m around a short segment near the origin.
    fn skewed_mesh_and_field() -> (Mesh, ThicknessField) {
        let mesh = Mesh::new(
            vec![[0.1, 0.2], [1.3, 0.1], [0.7, 1.1], [2.0, 1.6], [-0.4, 1.5]],
            vec![[0, 1, 2], [1, 3, 2], [0, 2, 4]],
            Vec::new(),
        )
        .expect("a valid mesh");
        let mut field = ThicknessField::uniform(1.0);
        field.segments.push(crate::physics::thickness::Segment {
            a: [0.0, 0.0],
            b: [0.1, 0.0],
            height: 0.2,
        });
        field.mollifier_width = 0.0;
        field.mollifier_spread = 0.5;
        (mesh, field)
    }

    #[test]
    fn thickness_mass_and_degraded_thickness_match_closed_forms_entry_by_entry() {
        let (mesh, field) = skewed_mesh_and_field();
        let el = Elements::new(
            &mesh,
            &Thickness::Field {
                field: field.clone(),
                sampling: Sampling::Nodal,
            },
        );
        // Nodal phase values inside and outside [0, 1], as the consistent mass produces, and
        // an η large enough for its term to count.
        let phase = [[0.9, -0.3, 0.4], [1.05, 0.2, 0.6], [0.0, 0.75, -0.1]];
        let eta = 0.05;
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let a = el.area[t];
            assert!(a > 0.0, "triangle {t} is not counter-clockwise");
            let h = nodes.map(|n| el.nodal_thickness[n]);
            // The thickness really varies over the element (else M^h is h times the mass).
            let spread =
                h.iter().copied().fold(0.0, f64::max) - h.iter().copied().fold(1.0, f64::min);
            assert!(spread > 0.05, "triangle {t}: h = {h:?}");
            // M^h_ij = Σ_k h_k ∫λ_k λ_i λ_j for P1 h. The degree-4 rule is exact for these
            // cubics up to its 15-digit weights, and each entry sums six products of O(|T|)
            // terms, so 1e-14·|T| is a few units of round-off; a lumped or h-free M^h is off
            // by O(|T|·0.1).
            for i in 0..3 {
                for j in 0..3 {
                    let exact: f64 = (0..3).map(|k| h[k] * cubic_integral(a, [i, j, k])).sum();
                    let got = el.thickness_mass[t][sym3(i, j)];
                    assert!(
                        (got - exact).abs() < 1e-14 * a,
                        "triangle {t}, M^h[{i}][{j}]: {got} vs {exact}"
                    );
                }
            }
            // ∫h = Σ_k h_k ∫λ_k, with ∫λ_k = 2|T|·1!/3! = |T|/3.
            let hint = h.iter().sum::<f64>() * monomial_integral(a, [1, 0, 0]);
            assert!((el.thickness_integral[t] - hint).abs() < 1e-14 * a);
            // ∫(s² + η) h = Σ_ijk s_i s_j h_k ∫λ_i λ_j λ_k + η ∫h: the elasticity weight.
            let s = phase[t];
            let mut exact = eta * hint;
            for i in 0..3 {
                for j in 0..3 {
                    for (k, hk) in h.iter().enumerate() {
                        exact += s[i] * s[j] * hk * cubic_integral(a, [i, j, k]);
                    }
                }
            }
            let got = el.degraded_thickness(t, s, eta);
            assert!(
                (got - exact).abs() < 1e-14 * a,
                "triangle {t}: ∫(s²+η)h = {got} vs {exact}"
            );
        }
    }

    /// A vertical thin-ice band at x = `center` across a `width` × `height` floe (the segment
    /// overshoots the floe, so the distance is |x − center|): h = H for |x − center| ≤ d_m,
    /// then a Gaussian return to 1 m.
    fn band(center: f64, height: f64, width_m: f64, spread: f64) -> ThicknessField {
        let mut field = ThicknessField::uniform(1.0);
        field.segments.push(crate::physics::thickness::Segment {
            a: [center, -10.0 * height],
            b: [center, 11.0 * height],
            height: 0.3,
        });
        field.mollifier_width = width_m;
        field.mollifier_spread = spread;
        field
    }

    #[test]
    fn quadrature_sampling_equals_nodal_where_the_thickness_is_constant_on_the_element() {
        // On an element where h is constant, h is also its own P1 interpolant, so both
        // samplings integrate the same function exactly: they agree to round-off. The band
        // is h = 0.3 for |x − 30| ≤ 3 (on mesh lines), and beyond
        // |x − 30| ≥ 3 + sqrt(2σ·40) the Gaussian term is below e^−40 ≈ 4e-18, under half an
        // ulp of 1: h = 1 exactly there. In between the two samplings must differ.
        let (center, d_m, spread) = (30.0, 3.0, 2.0);
        let far = d_m + (2.0 * spread * 40.0f64).sqrt();
        let mesh = Mesh::rectangle(60.0, 6.0, 60, 6, Diagonal::Right);
        let field = band(center, 6.0, d_m, spread);
        let (nodal, sampled) = both_samplings(&mesh, &field);
        let (mut inside, mut outside, mut largest_between) = (0, 0, 0.0f64);
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let d = nodes.map(|n| (mesh.nodes()[n][0] - center).abs());
            let difference = (0..6)
                .map(|k| (nodal.thickness_mass[t][k] - sampled.thickness_mass[t][k]).abs())
                .fold(
                    (nodal.thickness_integral[t] - sampled.thickness_integral[t]).abs(),
                    f64::max,
                );
            // Entries are O(|T|) = O(0.5 m³); 1e-15 relative is a few ulps.
            if d.iter().all(|&v| v <= d_m) {
                inside += 1;
                assert!(difference < 1e-15, "triangle {t} in the band: {difference}");
            } else if d.iter().all(|&v| v >= far) {
                outside += 1;
                assert!(
                    difference < 1e-15,
                    "triangle {t} in intact ice: {difference}"
                );
            } else {
                largest_between = largest_between.max(difference);
            }
        }
        assert!(inside >= 60 && outside >= 60, "{inside} {outside}");
        assert!(largest_between > 1e-3, "{largest_between}");
    }

    #[test]
    fn quadrature_sampling_converges_to_nodal_at_second_order() {
        // For a smooth h (this one is C¹ with a bounded second derivative: the Gaussian starts
        // at ξ = 0 with zero slope) the P1 interpolant is O(cell²) from h, so the two
        // samplings' thickness integrals and M^h differ by O(cell²) per unit area. Summed
        // over all elements (absolute values, so no cancellation can fake a rate), halving
        // the cell must divide the difference by 4: observed rates within 0.15 of 2 on cells
        // of a quarter of the Gaussian width sqrt(2σ) = 2 m and below.
        let field = band(10.0, 4.0, 1.0, 2.0);
        let difference = |n: usize| -> f64 {
            let mesh = Mesh::rectangle(20.0, 4.0, 5 * n, n, Diagonal::Right);
            let (nodal, sampled) = both_samplings(&mesh, &field);
            (0..mesh.triangles().len())
                .map(|t| {
                    (nodal.thickness_integral[t] - sampled.thickness_integral[t]).abs()
                        + (0..6)
                            .map(|k| {
                                (nodal.thickness_mass[t][k] - sampled.thickness_mass[t][k]).abs()
                            })
                            .sum::<f64>()
                })
                .sum()
        };
        let errors: Vec<f64> = [8, 16, 32, 64].map(difference).to_vec();
        let rates: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        for &r in &rates {
            assert!(
                (r - 2.0).abs() < 0.15,
                "rates {rates:?} (differences {errors:?})"
            );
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
