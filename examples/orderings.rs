//! The fill-reducing orderings compared on the elasticity pattern of the paper's floe: for
//! each k given, a k × k mesh of the structured kind (one diagonal per cell, two unknowns per
//! node, the east side held), AMD and nested dissection: factor entries, the time of the
//! ordering with the symbolic factorisation, of two numeric factorisations and of one solve.
//! The values are a diagonally dominant matrix of that pattern (the times depend on the
//! pattern only).
//!
//!     cargo run --release --example orderings -- 200 400 1000

use floecrack::linalg::{Ordering, SpdSystem};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let mut sizes = Vec::new();
    for arg in std::env::args().skip(1) {
        match arg.parse::<usize>() {
            Ok(k) if k >= 1 => sizes.push(k),
            _ => {
                eprintln!("orderings: `{arg}` is not a mesh size (a whole number of at least 1)");
                return ExitCode::from(2);
            }
        }
    }
    if sizes.is_empty() {
        sizes = vec![200, 400];
    }
    for k in sizes {
        if let Err(e) = compare(k) {
            eprintln!("orderings: {k} × {k}: {e}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}

/// The unknowns of each triangle of the k × k mesh: nodes (i, j), i, j ≤ k, unknowns 2 per
/// node in node order, none on the held east side i = k.
fn elements(k: usize) -> (usize, Vec<[Option<usize>; 6]>) {
    let unknown = |i: usize, j: usize, c: usize| (i < k).then(|| 2 * (j * k + i) + c);
    let mut elements = Vec::with_capacity(2 * k * k);
    for j in 0..k {
        for i in 0..k {
            for triangle in [
                [(i, j), (i + 1, j), (i + 1, j + 1)],
                [(i, j), (i + 1, j + 1), (i, j + 1)],
            ] {
                let mut e = [None; 6];
                for (a, &(p, q)) in triangle.iter().enumerate() {
                    e[2 * a] = unknown(p, q, 0);
                    e[2 * a + 1] = unknown(p, q, 1);
                }
                elements.push(e);
            }
        }
    }
    (2 * k * (k + 1), elements)
}

fn compare(k: usize) -> Result<(), floecrack::linalg::LinalgError> {
    let (n, elements) = elements(k);
    for ordering in [Ordering::Amd, Ordering::NestedDissection] {
        let mut system = SpdSystem::from_elements_ordered(
            "elasticity pattern",
            n,
            elements.iter().map(|e| &e[..]),
            ordering,
        )?;
        let (col_ptr, row_idx) = {
            let (c, r) = system.lower_pattern();
            (c.to_vec(), r.to_vec())
        };
        let mut degree = vec![0.0; n];
        for c in 0..n {
            for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
                if r != c {
                    degree[r] += 1.0;
                    degree[c] += 1.0;
                }
            }
        }
        let values = system.values_mut();
        for c in 0..n {
            for p in col_ptr[c]..col_ptr[c + 1] {
                values[p] = if row_idx[p] == c {
                    degree[c] + 1.0
                } else {
                    -1.0
                };
            }
        }
        let started = Instant::now();
        system.prepare_factorization()?;
        let symbolic = started.elapsed().as_secs_f64();
        let mut factor = [0.0; 2];
        for f in &mut factor {
            let started = Instant::now();
            system.factorize()?;
            *f = started.elapsed().as_secs_f64();
        }
        let mut x = vec![1.0; n];
        let started = Instant::now();
        system.solve_in_place(&mut x);
        let solve = started.elapsed().as_secs_f64();
        println!(
            "{k} × {k} ({n} unknowns), {ordering:?}: {} factor entries; ordering and symbolic \
             factor {symbolic:.2} s, factorisations {:.2} and {:.2} s, solve {solve:.3} s",
            system.factor_nnz(),
            factor[0],
            factor[1]
        );
    }
    Ok(())
}
