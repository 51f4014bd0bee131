//! The smoother: nodal (2 × 2 block) Gauss–Seidel sweeps on a level, the inverses of its
//! diagonal blocks, and the level's residual.

use super::cycle::LevelValues;
use super::pattern::{LevelPattern, Pattern};
use crate::linalg::LinalgError;

/// The inverses of the nodal diagonal blocks of a level's matrix.
pub(super) fn invert_blocks(
    pattern: &LevelPattern,
    level: &mut LevelValues,
) -> Result<(), LinalgError> {
    let m = &pattern.matrix;
    let entry = |r: usize, c: usize| {
        m.row(r)
            .find(|&k| m.col[k] as usize == c)
            .map_or(0.0, |k| level.values[k])
    };
    for (b, inverse) in level.inverse_blocks.iter_mut().enumerate() {
        let (start, end) = (pattern.blocks[b], pattern.blocks[b + 1]);
        *inverse = if end - start == 1 {
            let d = entry(start, start);
            if d.is_nan() || d <= 0.0 {
                return Err(LinalgError::NotPositiveDefinite("multigrid level"));
            }
            [1.0 / d, 0.0, 0.0, 0.0]
        } else {
            let (a, c, d) = (
                entry(start, start),
                entry(start, start + 1),
                entry(start + 1, start + 1),
            );
            let det = a * d - c * c;
            if a.is_nan() || det.is_nan() || a <= 0.0 || det <= 0.0 {
                return Err(LinalgError::NotPositiveDefinite("multigrid level"));
            }
            [d / det, -c / det, -c / det, a / det]
        };
    }
    Ok(())
}

/// One nodal block Gauss–Seidel sweep on A x = b (forward, or `backward`): each block's
/// unknowns are replaced by the solution of its rows with the other unknowns held.
pub(super) fn gauss_seidel(pattern: &LevelPattern, level: &mut LevelValues, backward: bool) {
    let m = &pattern.matrix;
    let blocks = level.inverse_blocks.len();
    for step in 0..blocks {
        let b = if backward { blocks - 1 - step } else { step };
        let (start, end) = (pattern.blocks[b], pattern.blocks[b + 1]);
        let mut res = [0.0; 2];
        for (p, r) in (start..end).enumerate() {
            let mut sum = level.b[r];
            for k in m.row(r) {
                sum -= level.values[k] * level.x[m.col[k] as usize];
            }
            res[p] = sum;
        }
        let inv = &level.inverse_blocks[b];
        if end - start == 1 {
            level.x[start] += inv[0] * res[0];
        } else {
            level.x[start] += inv[0] * res[0] + inv[1] * res[1];
            level.x[start + 1] += inv[2] * res[0] + inv[3] * res[1];
        }
    }
}

/// r = b − A x on a level.
pub(super) fn residual(m: &Pattern, level: &mut LevelValues) {
    for (row, r) in level.r.iter_mut().enumerate() {
        let mut sum = level.b[row];
        for k in m.row(row) {
            sum -= level.values[k] * level.x[m.col[k] as usize];
        }
        *r = sum;
    }
}
