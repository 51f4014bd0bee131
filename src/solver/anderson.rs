//! Anderson acceleration of the staggered fixed-point iteration on the phase field
//! (Walker & Ni 2011; used for phase-field fracture by Storvik et al. 2021).
//!
//! One staggered iteration is a map s ↦ G(s) = S(U(s)): solve elasticity for s, then the
//! phase field for that u. Plain iteration takes s_{k+1} = G(s_k) and contracts slowly near
//! the critical load (factor ≈ 0.9). Anderson's method keeps the last m residuals
//! f_j = G(s_j) − s_j and takes s_{k+1} = G(s_k) − ΔG γ, with γ minimising ‖f_k − ΔF γ‖₂
//! over the differences of the history. Its fixed points are those of G. It extrapolates
//! only in the tail of the iteration, once the residual is small and falling, so that it
//! converges to the same state as the plain iteration. Two safeguards fall back to the plain step and forget the history: here,
//! whenever the residual grows; in the solver, whenever an extrapolated iterate would raise
//! the total potential, which plain alternation never does.

/// Anderson acceleration with a history of `depth` differences, for vectors of one length.
/// All work vectors are allocated once.
#[derive(Debug, Clone)]
pub struct Anderson {
    depth: usize,
    /// Differences of residuals, newest last (ring of `depth` columns).
    delta_f: Vec<Vec<f64>>,
    /// Differences of map values, matching `delta_f`.
    delta_g: Vec<Vec<f64>>,
    /// Columns in use, and the next slot of the ring.
    len: usize,
    next_slot: usize,
    previous_f: Vec<f64>,
    previous_g: Vec<f64>,
    previous_norm: f64,
    has_previous: bool,
    /// Consecutive iterations whose residual fell.
    decreases: usize,
    /// Orthonormalised copies of the columns (modified Gram–Schmidt workspace).
    q: Vec<Vec<f64>>,
    r: Vec<f64>,
    f: Vec<f64>,
    /// Steps that used the history, and restarts of it, since creation.
    pub accelerated_steps: usize,
    pub restarts: usize,
}

/// A residual may grow by this factor from one iteration to the next before the history is
/// dropped (the plain step is taken instead).
const RESTART_GROWTH: f64 = 1.0;

/// Extrapolation starts only after the residual has fallen this many iterations in a row…
const WARMUP: usize = 2;

/// …and only once max|G(s) − s| is below this. While a crack is still running through the
/// floe the staggered map is far from linear and its residual rises and falls; there the
/// plain steps are taken, so that the iteration follows the plain method's path to the same
/// crack (extrapolating from the first iteration on reached a different crack on one of
/// eight small test floes). In the tail, where the plain iteration contracts slowly, the
/// extrapolation is what saves the iterations.
const ACTIVE_BELOW: f64 = 1e-2;

/// The accelerated step may differ from the plain one by at most this many times the
/// residual (max norm); beyond that the extrapolation is not trusted.
const MAX_EXTRAPOLATION: f64 = 100.0;

impl Anderson {
    /// Acceleration of vectors of length `n` with `depth` ≥ 1 differences kept.
    pub fn new(n: usize, depth: usize) -> Anderson {
        let depth = depth.max(1);
        Anderson {
            depth,
            delta_f: vec![vec![0.0; n]; depth],
            delta_g: vec![vec![0.0; n]; depth],
            len: 0,
            next_slot: 0,
            previous_f: vec![0.0; n],
            previous_g: vec![0.0; n],
            previous_norm: f64::INFINITY,
            has_previous: false,
            decreases: 0,
            q: vec![vec![0.0; n]; depth],
            r: vec![0.0; depth * depth],
            f: vec![0.0; n],
            accelerated_steps: 0,
            restarts: 0,
        }
    }

    /// Forgets the history (at the start of a load step).
    pub fn reset(&mut self) {
        self.len = 0;
        self.next_slot = 0;
        self.has_previous = false;
        self.previous_norm = f64::INFINITY;
        self.decreases = 0;
    }

    /// Given the current iterate `x` and its image `g` = G(x), writes the next iterate into
    /// `out`. Returns whether the step used the history (false: the plain step g).
    pub fn step(&mut self, x: &[f64], g: &[f64], out: &mut [f64]) -> bool {
        let n = x.len();
        for i in 0..n {
            self.f[i] = g[i] - x[i];
        }
        let norm = self.f.iter().map(|v| v * v).sum::<f64>().sqrt();
        let max_f = self.f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if self.has_previous && norm > RESTART_GROWTH * self.previous_norm {
            if self.len > 0 {
                self.restarts += 1;
            }
            self.len = 0;
            self.next_slot = 0;
            self.decreases = 0;
        } else if self.has_previous {
            self.decreases += 1;
            let slot = self.next_slot;
            for (d, (f, pf)) in self.delta_f[slot]
                .iter_mut()
                .zip(self.f.iter().zip(&self.previous_f))
            {
                *d = f - pf;
            }
            for (d, (g, pg)) in self.delta_g[slot]
                .iter_mut()
                .zip(g.iter().zip(&self.previous_g))
            {
                *d = g - pg;
            }
            self.next_slot = (slot + 1) % self.depth;
            self.len = (self.len + 1).min(self.depth);
        }
        self.previous_f.copy_from_slice(&self.f);
        self.previous_g.copy_from_slice(g);
        self.previous_norm = norm;
        self.has_previous = true;
        out.copy_from_slice(g);
        if self.len == 0 || self.decreases < WARMUP || max_f > ACTIVE_BELOW {
            return false;
        }
        // Least squares min ‖f − ΔF γ‖ by modified Gram–Schmidt on the columns in use;
        // columns that add nothing new (relative size below 1e-10) are skipped.
        let m = self.len;
        let mut kept = [usize::MAX; 64];
        let mut rank = 0;
        for c in 0..m.min(64) {
            let col = &self.delta_f[c];
            let col_norm = col.iter().map(|v| v * v).sum::<f64>().sqrt();
            self.q[rank].copy_from_slice(col);
            for k in 0..rank {
                let dot: f64 = self.q[k]
                    .iter()
                    .zip(&self.q[rank])
                    .map(|(a, b)| a * b)
                    .sum();
                self.r[k * self.depth + rank] = dot;
                let (head, tail) = self.q.split_at_mut(rank);
                for (t, h) in tail[0].iter_mut().zip(&head[k]) {
                    *t -= dot * h;
                }
            }
            let rest = self.q[rank].iter().map(|v| v * v).sum::<f64>().sqrt();
            if rest <= 1e-10 * col_norm || rest == 0.0 {
                continue;
            }
            for v in &mut self.q[rank] {
                *v /= rest;
            }
            self.r[rank * self.depth + rank] = rest;
            kept[rank] = c;
            rank += 1;
        }
        if rank == 0 {
            return false;
        }
        // γ solves R γ = Qᵀ f (back substitution).
        let mut gamma = [0.0f64; 64];
        for k in (0..rank).rev() {
            let mut v: f64 = self.q[k].iter().zip(&self.f).map(|(a, b)| a * b).sum();
            for (j, gj) in gamma.iter().enumerate().take(rank).skip(k + 1) {
                v -= self.r[k * self.depth + j] * gj;
            }
            gamma[k] = v / self.r[k * self.depth + k];
        }
        let mut largest_move: f64 = 0.0;
        for i in 0..n {
            let mut correction = 0.0;
            for k in 0..rank {
                correction += gamma[k] * self.delta_g[kept[k]][i];
            }
            out[i] = g[i] - correction;
            largest_move = largest_move.max(correction.abs());
        }
        if !largest_move.is_finite() || largest_move > MAX_EXTRAPOLATION * max_f.max(1e-300) {
            out.copy_from_slice(g);
            self.restarts += 1;
            self.len = 0;
            self.next_slot = 0;
            return false;
        }
        self.accelerated_steps += 1;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The linear map G(x) = A x + b with a contraction A: once the residual is small and
    /// falling, Anderson with full depth solves it like GMRES on (I − A) x = b, in about
    /// n + 1 further steps.
    #[test]
    fn accelerates_a_slow_linear_contraction() {
        let n = 4;
        let a = [0.95, 0.9, 0.5, -0.3];
        let b = [1.0, -2.0, 0.5, 3.0];
        let fixed: Vec<f64> = (0..n).map(|i| b[i] / (1.0 - a[i])).collect();
        let map = |x: &[f64]| -> Vec<f64> { (0..n).map(|i| a[i] * x[i] + b[i]).collect() };
        // Start within the active range (residual below 1e-2).
        let mut x: Vec<f64> = fixed.iter().map(|v| v + 1e-3).collect();
        let mut aa = Anderson::new(n, 5);
        let mut out = vec![0.0; n];
        for _ in 0..9 {
            let g = map(&x);
            aa.step(&x, &g, &mut out);
            x.copy_from_slice(&out);
        }
        let err = (0..n).map(|i| (x[i] - fixed[i]).abs()).fold(0.0, f64::max);
        // Plain iteration would still be 1e-3·0.95⁹ ≈ 6e-4 off after 9 steps.
        assert!(err < 1e-12, "error {err}");
        assert!(aa.accelerated_steps >= 5);
    }

    #[test]
    fn a_large_or_growing_residual_takes_the_plain_step() {
        let mut aa = Anderson::new(1, 3);
        let mut out = vec![0.0];
        // A residual above the active range: plain steps only, however it falls.
        for (x, g) in [(0.0, 1.0), (1.0, 1.5), (1.5, 1.75), (1.75, 1.875)] {
            assert!(!aa.step(&[x], &[g], &mut out));
            assert_eq!(out, vec![g]);
        }
        // Falling residuals below 1e-2 are extrapolated …
        let mut aa = Anderson::new(1, 3);
        let map = |x: f64| 0.5 * x + 1.0;
        let mut x = 2.0 - 8e-3;
        let mut accelerated = false;
        for _ in 0..4 {
            accelerated |= aa.step(&[x], &[map(x)], &mut out);
            x = out[0];
        }
        assert!(accelerated);
        assert!((x - 2.0).abs() < 1e-12);
        // … and a growing one drops the history and takes the plain step.
        assert!(!aa.step(&[x], &[x + 5e-3], &mut out));
        assert_eq!(out, vec![x + 5e-3]);
        assert_eq!(aa.restarts, 1);
    }
}
