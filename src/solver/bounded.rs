//! Bound-constrained quadratic programmes: minimise q(x) = ½xᵀAx − bᵀx over the box
//! lo ≤ x ≤ hi (lo may be −∞, hi may be +∞) for a symmetric positive (semi)definite A: the
//! phase-field half-step with the irreversibility bound s ≤ s_committed or with AT1's
//! 0 ≤ s ≤ 1 (docs/model.md, Irreversibility and AT1).
//!
//! The method is MPRGP (modified proportioning with reduced gradient projections; Dostál and
//! Schöberl, Comput. Optim. Appl. 30, 2005), a relative of Moré and Toraldo's GPCG: conjugate
//! gradients on the current free set while the free part φ of the gradient dominates the
//! chopped part β (the components at a bound that point into the box); an *expansion* step
//! (the largest feasible CG step, then a fixed-length projected gradient step of length
//! ᾱ ≤ 2/‖A‖) when a CG step would leave the box; a *proportioning* step along −β, which
//! frees active unknowns, when β dominates. For SPD A it converges to the unique minimiser
//! from any start (R-linearly, Dostál and Schöberl's theorem). It runs on the Jacobi-scaled
//! problem y = D^{1/2}x (D = diag A), which keeps the box a box and gives CG the Jacobi
//! preconditioner of the unconstrained phase solve.

use crate::linalg::SpdSystem;

/// Γ of MPRGP: a CG step is taken while ‖β‖² ≤ Γ²·φ̃ᵀφ (Dostál's usual choice, 1).
const PROPORTIONING: f64 = 1.0;

/// Work vectors of [`solve_box_qp`], owned by the caller so that repeated solves allocate
/// nothing.
#[derive(Debug, Clone, Default)]
pub struct BoxWorkspace {
    /// D^{-1/2}.
    scale: Vec<f64>,
    y: Vec<f64>,
    g: Vec<f64>,
    p: Vec<f64>,
    ap: Vec<f64>,
    phi: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
}

impl BoxWorkspace {
    /// Work vectors for programmes of `n` unknowns.
    pub fn new(n: usize) -> BoxWorkspace {
        let v = || vec![0.0; n];
        BoxWorkspace {
            scale: v(),
            y: v(),
            g: v(),
            p: v(),
            ap: v(),
            phi: v(),
            lo: v(),
            hi: v(),
            rhs: v(),
            tmp: v(),
        }
    }
}

/// How a bound-constrained solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxOutcome {
    /// MPRGP steps (CG, expansion or proportioning), one or two products with A each.
    pub iterations: usize,
    /// Whether the projected gradient met the tolerance.
    pub converged: bool,
    /// Unknowns at a bound at the end.
    pub active: usize,
}

/// y ← S A S v with S = diag(`scale`), using `tmp`.
fn scaled_multiply(system: &SpdSystem, scale: &[f64], v: &[f64], tmp: &mut [f64], out: &mut [f64]) {
    for ((t, s), x) in tmp.iter_mut().zip(scale).zip(v) {
        *t = s * x;
    }
    system.multiply(tmp, out);
    for (o, s) in out.iter_mut().zip(scale) {
        *o *= s;
    }
}

/// The largest step α ≥ 0 with lo ≤ y − α d ≤ hi.
fn feasible_step(y: &[f64], d: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    let mut alpha = f64::INFINITY;
    for i in 0..y.len() {
        let step = if d[i] > 0.0 {
            (y[i] - lo[i]) / d[i]
        } else if d[i] < 0.0 {
            (y[i] - hi[i]) / d[i]
        } else {
            continue;
        };
        alpha = alpha.min(step.max(0.0));
    }
    alpha
}

/// The free part φ of the gradient g at y (zero at a bound).
fn free_gradient(y: &[f64], g: &[f64], lo: &[f64], hi: &[f64], phi: &mut [f64]) {
    for i in 0..y.len() {
        phi[i] = if y[i] > lo[i] && y[i] < hi[i] {
            g[i]
        } else {
            0.0
        };
    }
}

/// Minimises ½xᵀAx − bᵀx over `lower` ≤ x ≤ `upper` (per entry; ±∞ allowed, lower ≤ upper)
/// Minimises ½xᵀAx − bᵀx over `lower` ≤ x ≤ `upper` (per entry; ±∞ allowed, lower ≤ upper)
/// from the start in `x` (projected onto the box first), A the current values of `system`
/// (symmetric, positive diagonal). Stops when the Jacobi-scaled projected gradient, the
/// correction D⁻¹g^P a Jacobi step would predict, is at most `tolerance` at every entry, or
/// after `max_iterations` steps. The result is feasible exactly: unknowns at a bound hold the
/// bound's value itself.
#[allow(clippy::too_many_arguments)]
pub fn solve_box_qp(
    system: &SpdSystem,
    b: &[f64],
    lower: &[f64],
    upper: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
    work: &mut BoxWorkspace,
) -> BoxOutcome {
    let alpha_bar = scale_programme(system, b, lower, upper, x, work);
    let BoxWorkspace {
        scale,
        y,
        g,
        p,
        ap,
        phi,
        lo,
        hi,
        rhs,
        tmp,
    } = work;
    let programme = Scaled {
        system,
        scale,
        lo,
        hi,
        rhs,
        alpha_bar,
    };
    let mut it = Iterate {
        y,
        g,
        p,
        ap,
        phi,
        tmp,
    };
    programme.restart(&mut it);
    let mut iterations = 0;
    let mut converged = false;
    let mut fresh = true;
    loop {
        let (beta2, reduced, largest) = programme.gradient_parts(&it);
        if largest <= tolerance {
            if fresh {
                converged = true;
                break;
            }
            // Confirm against the gradient recomputed from y, free of update drift.
            programme.restart(&mut it);
            fresh = true;
            continue;
        }
        if iterations >= max_iterations || !largest.is_finite() {
            break;
        }
        iterations += 1;
        fresh = false;
        if beta2 <= PROPORTIONING * PROPORTIONING * reduced {
            match programme.conjugate_gradient_step(&mut it) {
                Step::Conjugate => {}
                Step::Expanded => fresh = true,
                Step::Unbounded => break,
            }
        } else {
            programme.proportioning_step(&mut it, beta2);
        }
    }
    let active = programme.unscale(it.y, lower, upper, x);
    BoxOutcome {
        iterations,
        converged,
        active,
    }
}

/// Sets up the Jacobi-scaled programme in `work`: S = D^{-1/2} in `scale`, the box
/// lo ≤ y ≤ hi of y = S⁻¹x, the start y (the start `x` scaled and projected onto the box)
/// and the right-hand side S b; returns MPRGP's step length ᾱ.
fn scale_programme(
    system: &SpdSystem,
    b: &[f64],
    lower: &[f64],
    upper: &[f64],
    x: &[f64],
    work: &mut BoxWorkspace,
) -> f64 {
    let n = x.len();
    let BoxWorkspace {
        scale,
        y,
        lo,
        hi,
        rhs,
        tmp,
        ..
    } = work;
    system.diagonal(scale);
    for s in scale.iter_mut() {
        *s = 1.0 / s.sqrt();
    }
    for i in 0..n {
        lo[i] = lower[i] / scale[i];
        hi[i] = upper[i] / scale[i];
        y[i] = (x[i] / scale[i]).clamp(lo[i], hi[i]);
        rhs[i] = scale[i] * b[i];
    }
    // ᾱ = 1/λ̄ with λ̄ = max_i (S|A|S·1)_i ≥ ‖SAS‖ (Gershgorin): within MPRGP's (0, 2/‖A‖].
    system.multiply_abs(scale, tmp);
    let bound = (0..n).fold(0.0f64, |m, i| m.max(scale[i] * tmp[i]));
    if bound > 0.0 { 1.0 / bound } else { 1.0 }
}

/// aᵀb.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>()
}

/// The Jacobi-scaled programme, fixed while MPRGP runs: S = diag(`scale`) = D^{-1/2}, the box
/// `lo` ≤ y ≤ `hi` of y = S⁻¹x, the right-hand side `rhs` = S b, and the step length ᾱ of
/// the projected gradient steps.
struct Scaled<'a> {
    system: &'a SpdSystem,
    scale: &'a [f64],
    lo: &'a [f64],
    hi: &'a [f64],
    rhs: &'a [f64],
    alpha_bar: f64,
}

/// What MPRGP updates: the iterate y, the gradient g at y, the search direction p, A p (of
/// the scaled system), the free gradient φ, and a work vector.
struct Iterate<'a> {
    y: &'a mut [f64],
    g: &'a mut [f64],
    p: &'a mut [f64],
    ap: &'a mut [f64],
    phi: &'a mut [f64],
    tmp: &'a mut [f64],
}

/// What a conjugate-gradient step did.
enum Step {
    /// A full CG step, inside the box.
    Conjugate,
    /// An expansion step: to the boundary of the box, then a projected gradient step; the
    /// gradient is recomputed from y.
    Expanded,
    /// A direction of zero curvature and no bound along it: the programme has no minimiser.
    Unbounded,
}

impl Scaled<'_> {
    /// g = S A S y − S b, using `tmp`.
    fn gradient(&self, y: &[f64], g: &mut [f64], tmp: &mut [f64]) {
        scaled_multiply(self.system, self.scale, y, tmp, g);
        for (gi, ri) in g.iter_mut().zip(self.rhs.iter()) {
            *gi -= ri;
        }
    }

    /// The gradient recomputed from y, its free part φ, and p = φ.
    fn restart(&self, it: &mut Iterate) {
        let Iterate {
            y, g, p, phi, tmp, ..
        } = it;
        self.gradient(y, g, tmp);
        free_gradient(y, g, self.lo, self.hi, phi);
        p.copy_from_slice(phi);
    }

    /// ‖β‖² of the chopped gradient, φ̃ᵀφ of the free gradient, and the largest entry of the
    /// Jacobi-scaled projected gradient.
    fn gradient_parts(&self, it: &Iterate) -> (f64, f64, f64) {
        let (y, g) = (&*it.y, &*it.g);
        let (lo, hi, scale, alpha_bar) = (self.lo, self.hi, self.scale, self.alpha_bar);
        // The chopped and free gradients, and the Jacobi-scaled projected gradient.
        let (mut beta2, mut reduced, mut largest) = (0.0, 0.0, 0.0f64);
        for i in 0..y.len() {
            let gi = g[i];
            let (phi_i, beta_i) = if y[i] > lo[i] && y[i] < hi[i] {
                (gi, 0.0)
            } else if y[i] <= lo[i] {
                (0.0, gi.min(0.0))
            } else {
                (0.0, gi.max(0.0))
            };
            beta2 += beta_i * beta_i;
            // φ̃: the free gradient shortened so that a step of ᾱ stays in the box.
            let tilde = if phi_i > 0.0 {
                phi_i.min((y[i] - lo[i]) / alpha_bar)
            } else {
                phi_i.max((y[i] - hi[i]) / alpha_bar)
            };
            reduced += tilde * phi_i;
            largest = largest.max((scale[i] * (phi_i + beta_i)).abs());
        }
        (beta2, reduced, largest)
    }

    /// A CG step along p, or, when it would leave the box, an expansion step.
    fn conjugate_gradient_step(&self, it: &mut Iterate) -> Step {
        let (lo, hi) = (self.lo, self.hi);
        let Iterate {
            y,
            g,
            p,
            ap,
            phi,
            tmp,
        } = it;
        let n = y.len();
        scaled_multiply(self.system, self.scale, p, tmp, ap);
        let pap = dot(p, ap);
        let gp = dot(g, p);
        let alpha_cg = if pap > 0.0 { gp / pap } else { f64::INFINITY };
        let alpha_f = feasible_step(y, p, lo, hi);
        if alpha_cg <= alpha_f {
            for i in 0..n {
                y[i] -= alpha_cg * p[i];
                g[i] -= alpha_cg * ap[i];
            }
            free_gradient(y, g, lo, hi, phi);
            let gamma = dot(phi, ap) / pap;
            for i in 0..n {
                p[i] = phi[i] - gamma * p[i];
            }
            return Step::Conjugate;
        }
        if !alpha_f.is_finite() {
            return Step::Unbounded;
        }
        // Expansion: to the boundary of the box, then a projected gradient step.
        for i in 0..n {
            y[i] = (y[i] - alpha_f * p[i]).clamp(lo[i], hi[i]);
            g[i] -= alpha_f * ap[i];
        }
        free_gradient(y, g, lo, hi, phi);
        for i in 0..n {
            y[i] = (y[i] - self.alpha_bar * phi[i]).clamp(lo[i], hi[i]);
        }
        self.restart(it);
        Step::Expanded
    }

    /// Proportioning: a step along the chopped gradient (‖β‖² = `beta2`), which frees
    /// unknowns at a bound.
    fn proportioning_step(&self, it: &mut Iterate, beta2: f64) {
        let (lo, hi) = (self.lo, self.hi);
        let Iterate {
            y,
            g,
            p,
            ap,
            phi,
            tmp,
        } = it;
        let n = y.len();
        for i in 0..n {
            phi[i] = if y[i] > lo[i] && y[i] < hi[i] {
                0.0
            } else if y[i] <= lo[i] {
                g[i].min(0.0)
            } else {
                g[i].max(0.0)
            };
        }
        scaled_multiply(self.system, self.scale, phi, tmp, ap);
        let dad = dot(phi, ap);
        let alpha = (beta2 / dad).min(feasible_step(y, phi, lo, hi));
        for i in 0..n {
            y[i] = (y[i] - alpha * phi[i]).clamp(lo[i], hi[i]);
            g[i] -= alpha * ap[i];
        }
        free_gradient(y, g, lo, hi, phi);
        p.copy_from_slice(phi);
    }

    /// x = S y, exactly at the bound where y is at one; returns how many unknowns are.
    fn unscale(&self, y: &[f64], lower: &[f64], upper: &[f64], x: &mut [f64]) -> usize {
        let (lo, hi, scale) = (self.lo, self.hi, self.scale);
        let mut active = 0;
        for i in 0..x.len() {
            x[i] = if y[i] <= lo[i] {
                active += 1;
                lower[i]
            } else if y[i] >= hi[i] {
                active += 1;
                upper[i]
            } else {
                (scale[i] * y[i]).clamp(lower[i], upper[i])
            };
        }
        active
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A dense SPD system of `n` unknowns (one "element" coupling all of them) with the
    /// entries `a(i, j)`.
    fn dense(n: usize, a: impl Fn(usize, usize) -> f64) -> SpdSystem {
        let all: Vec<Option<usize>> = (0..n).map(Some).collect();
        let mut sys = SpdSystem::from_elements("test", n, std::iter::once(&all[..])).unwrap();
        for i in 0..n {
            for j in 0..=i {
                let k = sys.position(i, j).unwrap();
                sys.values_mut()[k] = a(i, j);
            }
        }
        sys
    }

    /// Solves the dense system M x = r by Gaussian elimination with partial pivoting.
    #[allow(clippy::needless_range_loop)]
    fn dense_solve(mut m: Vec<Vec<f64>>, mut r: Vec<f64>) -> Vec<f64> {
        let n = r.len();
        for c in 0..n {
            let piv = (c..n)
                .max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))
                .unwrap();
            m.swap(c, piv);
            r.swap(c, piv);
            for row in c + 1..n {
                let f = m[row][c] / m[c][c];
                for k in c..n {
                    m[row][k] -= f * m[c][k];
                }
                r[row] -= f * r[c];
            }
        }
        let mut x = vec![0.0; n];
        for c in (0..n).rev() {
            let s: f64 = (c + 1..n).map(|k| m[c][k] * x[k]).sum();
            x[c] = (r[c] - s) / m[c][c];
        }
        x
    }

    fn objective(a: &[Vec<f64>], b: &[f64], x: &[f64]) -> f64 {
        let n = x.len();
        let mut q = 0.0;
        for i in 0..n {
            for j in 0..n {
                q += 0.5 * x[i] * a[i][j] * x[j];
            }
            q -= b[i] * x[i];
        }
        q
    }

    /// The brute-force minimiser: every assignment of each unknown to its lower bound, its
    /// upper bound or free (3ⁿ faces), the free ones solved exactly; the best feasible point.
    fn brute_force(a: &[Vec<f64>], b: &[f64], lo: &[f64], hi: &[f64]) -> Vec<f64> {
        let n = b.len();
        let mut best: Option<(f64, Vec<f64>)> = None;
        for code in 0..3usize.pow(n as u32) {
            let mut x = vec![0.0; n];
            let mut free = Vec::new();
            let mut c = code;
            let mut possible = true;
            for i in 0..n {
                match c % 3 {
                    0 => free.push(i),
                    1 => x[i] = lo[i],
                    _ => x[i] = hi[i],
                }
                if !x[i].is_finite() {
                    possible = false;
                }
                c /= 3;
            }
            if !possible {
                continue;
            }
            let m: Vec<Vec<f64>> = free
                .iter()
                .map(|&i| free.iter().map(|&j| a[i][j]).collect())
                .collect();
            let r: Vec<f64> = free
                .iter()
                .map(|&i| {
                    b[i] - (0..n)
                        .filter(|j| !free.contains(j))
                        .map(|j| a[i][j] * x[j])
                        .sum::<f64>()
                })
                .collect();
            for (&i, v) in free.iter().zip(dense_solve(m, r)) {
                x[i] = v;
            }
            if (0..n).all(|i| x[i] >= lo[i] - 1e-12 && x[i] <= hi[i] + 1e-12) {
                let q = objective(a, b, &x);
                if best.as_ref().is_none_or(|(bq, _)| q < *bq) {
                    best = Some((q, x));
                }
            }
        }
        best.expect("the box is not empty").1
    }

    #[test]
    fn matches_the_brute_force_minimiser_on_small_random_boxes() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let n = 6;
        let mut actives = 0;
        for trial in 0..30 {
            // A = BᵀB + 0.3 I: SPD with condition numbers up to a few hundred.
            let bm: Vec<Vec<f64>> = (0..n)
                .map(|_| (0..n).map(|_| rng.random_range(-1.0..1.0)).collect())
                .collect();
            let a: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            (0..n).map(|k| bm[k][i] * bm[k][j]).sum::<f64>()
                                + if i == j { 0.3 } else { 0.0 }
                        })
                        .collect()
                })
                .collect();
            let b: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let lo: Vec<f64> = (0..n)
                .map(|i| {
                    if i % 3 == 0 {
                        f64::NEG_INFINITY
                    } else {
                        rng.random_range(-1.0..0.0)
                    }
                })
                .collect();
            let hi: Vec<f64> = lo
                .iter()
                .map(|l| l.max(-1.0) + rng.random_range(0.2..1.5))
                .collect();
            let sys = dense(n, |i, j| a[i][j]);
            let mut x = vec![0.0; n];
            let mut work = BoxWorkspace::new(n);
            let out = solve_box_qp(&sys, &b, &lo, &hi, &mut x, 1e-13, 1000, &mut work);
            assert!(out.converged, "trial {trial}: {out:?}");
            actives += out.active;
            let exact = brute_force(&a, &b, &lo, &hi);
            // The minimiser is unique (A SPD) and the face solves are exact to round-off
            // times the condition number (≤ 1e3): 1e-9 is far above both.
            for i in 0..n {
                assert!(
                    (x[i] - exact[i]).abs() < 1e-9,
                    "trial {trial}: {x:?} vs {exact:?}"
                );
                assert!(x[i] >= lo[i] && x[i] <= hi[i], "infeasible {x:?}");
            }
        }
        // The boxes bind: on average more than one unknown per trial is at a bound.
        assert!(
            actives > 30,
            "only {actives} active unknowns over 30 trials"
        );
    }

    #[test]
    fn meets_the_kkt_conditions_on_a_phase_like_chain() {
        // A 1D P1 phase matrix on 400 nodes, cells of 5 with ℓ = 1 (the consistent mass makes
        // positive off-diagonals: not an M-matrix), a driving term that varies along the
        // chain, and the box s ≤ u_i with u_i = 1 except a dip, from a start outside it.
        let n = 400;
        let (h, l) = (5.0, 1.0);
        let psi = |i: usize| 0.5 + 3.0 * (-(((i as f64) - 200.0) / 20.0).powi(2)).exp();
        let pattern: Vec<[Option<usize>; 2]> = (0..n - 1).map(|i| [Some(i), Some(i + 1)]).collect();
        let mut sys = SpdSystem::from_elements("chain", n, pattern.iter().map(|e| &e[..])).unwrap();
        let mut b = vec![0.0; n];
        for e in 0..n - 1 {
            let w = 1.0 / (4.0 * l) + 0.5 * (psi(e) + psi(e + 1));
            for (p, q, v) in [
                (e, e, l / h + h / 3.0 * w),
                (e + 1, e + 1, l / h + h / 3.0 * w),
                (e + 1, e, -l / h + h / 6.0 * w),
            ] {
                let k = sys.position(p, q).unwrap();
                sys.values_mut()[k] += v;
            }
            b[e] += h / 2.0 / (4.0 * l);
            b[e + 1] += h / 2.0 / (4.0 * l);
        }
        let lower = vec![0.0; n];
        let upper: Vec<f64> = (0..n)
            .map(|i| if (150..170).contains(&i) { 0.2 } else { 1.0 })
            .collect();
        let mut x = vec![2.0; n];
        let mut work = BoxWorkspace::new(n);
        let tol = 1e-12;
        let out = solve_box_qp(&sys, &b, &lower, &upper, &mut x, tol, 10_000, &mut work);
        assert!(out.converged && out.active >= 20, "{out:?}");
        let mut g = vec![0.0; n];
        sys.multiply(&x, &mut g);
        let mut diag = vec![0.0; n];
        sys.diagonal(&mut diag);
        let (mut at_upper, mut free) = (0, 0);
        for i in 0..n {
            g[i] -= b[i];
            // Feasible exactly; the KKT conditions to the stopping tolerance on the Jacobi-
            // scaled gradient (the solver's own test), with a factor 10 for the recomputed
            // gradient's round-off.
            assert!(x[i] >= lower[i] && x[i] <= upper[i]);
            let r = g[i] / diag[i];
            if x[i] == upper[i] {
                at_upper += 1;
                assert!(
                    r <= 10.0 * tol,
                    "node {i} at its upper bound pulls inwards: {r}"
                );
            } else if x[i] == lower[i] {
                assert!(r >= -10.0 * tol, "node {i} at 0 pulls inwards: {r}");
            } else {
                free += 1;
                assert!(r.abs() <= 10.0 * tol, "free node {i}: residual {r}");
            }
        }
        // The dip holds its 20 nodes at 0.2; the rest of the chain (s < 1 under Ψ > 0) is free.
        assert!(
            at_upper >= 20 && free > 300,
            "{at_upper} at the bound, {free} free"
        );
        // Without the dip the bounds are inactive and the result is the unconstrained solve.
        let far = vec![f64::INFINITY; n];
        let mut y = vec![0.0; n];
        let out = solve_box_qp(
            &sys,
            &b,
            &vec![f64::NEG_INFINITY; n],
            &far,
            &mut y,
            tol,
            10_000,
            &mut work,
        );
        assert!(out.converged && out.active == 0);
        sys.factorize().unwrap();
        let mut z = b.clone();
        sys.solve_in_place(&mut z);
        // Condition number of order ten after Jacobi scaling: 1e-10 is the stopping
        // tolerance with room.
        for i in 0..n {
            assert!((y[i] - z[i]).abs() < 1e-10, "{i}: {} vs {}", y[i], z[i]);
        }
    }

    #[test]
    fn clips_an_at1_solution_that_exceeds_one() {
        // The AT1 phase matrix of a 1D chain (cells of 1, ℓ = 1): (3ℓ/4)K + (ψ/G)M with ψ/G
        // = 2 on the middle third and 0 elsewhere, and b = 3/(32ℓ)∫N (docs/model.md, AT1). Where
        // ψ = 0 the unconstrained solution bulges above 1; the box 0 ≤ s ≤ 1 must clip it to
        // exactly 1 there and leave the damaged middle solving its equation.
        let n = 300;
        let (h, l) = (1.0, 1.0);
        let psi = |e: usize| if (100..200).contains(&e) { 2.0 } else { 0.0 };
        let pattern: Vec<[Option<usize>; 2]> = (0..n - 1).map(|i| [Some(i), Some(i + 1)]).collect();
        let mut sys = SpdSystem::from_elements("at1", n, pattern.iter().map(|e| &e[..])).unwrap();
        let mut b = vec![0.0; n];
        for e in 0..n - 1 {
            let k = 0.75 * l / h;
            for (p, q, v) in [
                (e, e, k + h / 3.0 * psi(e)),
                (e + 1, e + 1, k + h / 3.0 * psi(e)),
                (e + 1, e, -k + h / 6.0 * psi(e)),
            ] {
                let at = sys.position(p, q).unwrap();
                sys.values_mut()[at] += v;
            }
            b[e] += h / 2.0 * 3.0 / (32.0 * l);
            b[e + 1] += h / 2.0 * 3.0 / (32.0 * l);
        }
        sys.factorize().unwrap();
        let mut free = b.clone();
        sys.solve_in_place(&mut free);
        let bulge = free.iter().fold(0.0f64, |m, &v| m.max(v));
        assert!(
            bulge > 1.5,
            "the unconstrained solution should exceed 1: {bulge}"
        );
        let mut x = vec![1.0; n];
        let mut work = BoxWorkspace::new(n);
        let tol = 1e-12;
        let out = solve_box_qp(
            &sys,
            &b,
            &vec![0.0; n],
            &vec![1.0; n],
            &mut x,
            tol,
            20_000,
            &mut work,
        );
        assert!(out.converged, "{out:?}");
        let mut g = vec![0.0; n];
        sys.multiply(&x, &mut g);
        let mut diag = vec![0.0; n];
        sys.diagonal(&mut diag);
        let (mut at_one, mut damaged) = (0, 0);
        for i in 0..n {
            let r = (g[i] - b[i]) / diag[i];
            assert!((0.0..=1.0).contains(&x[i]), "{i}: {}", x[i]);
            if x[i] == 1.0 {
                // At the bound the energy would fall if s could rise: gradient ≤ 0.
                at_one += 1;
                assert!(r <= 10.0 * tol, "{i}: {r}");
            } else {
                damaged += 1;
                assert!(r.abs() <= 10.0 * tol, "{i}: {r}");
            }
        }
        // Homogeneous AT1 in the middle: s = 3G/(16ℓ₀hΨ) = (3/32)/2 = 0.047 away from its
        // ends; the intact thirds are clipped to exactly 1.
        assert!(
            at_one > 150 && damaged > 90,
            "{at_one} at 1, {damaged} below"
        );
        assert!((x[150] - 3.0 / 64.0).abs() < 1e-6, "{}", x[150]);
        assert_eq!((x[0], x[n - 1]), (1.0, 1.0));
    }
}
