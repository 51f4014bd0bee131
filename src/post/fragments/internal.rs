//! The cracks that stop inside a fragment: elongated bands of broken triangles within one
//! fragment, as their centre lines.

use super::outline::crack;
use super::{Crack, FragmentOptions, neighbour, triangle_centroid};
use crate::fem::Elements;
use crate::mesh::Mesh;

/// The cracks that stop inside a fragment: each edge-connected set of broken triangles (the
/// smallest nodal s below the threshold) that lies in one fragment, borders intact ice and is
/// elongated (at least three times as long as it is wide, by its principal second moments:
/// a damaged spot at a corner or load, or a ring of crushed ice along the boundary, is not a
/// crack). The polyline is the band's centre line: the
/// band's triangles binned along its principal axis (bins of two mean cell sizes), one point
/// per bin at the bin's area-weighted centroid, the two ends moved along the axis to the
/// outermost triangles' centroids. Its length is the broken band's, so it
/// exceeds the crack's by up to about the band's half-width at each tip, and it follows a
/// curved crack only where the crack runs monotonically along the principal axis.
pub(super) fn internal_cracks(
    mesh: &Mesh,
    elements: &Elements,
    s: &[f64],
    options: &FragmentOptions,
    label: &[usize],
) -> Vec<Crack> {
    let nodes = mesh.nodes();
    let triangles = mesh.triangles();
    let broken: Vec<bool> = triangles
        .iter()
        .map(|tri| tri.iter().any(|&n| s[n] < options.phase_threshold))
        .collect();
    let mut seen = vec![false; triangles.len()];
    let mut cracks = Vec::new();
    for seed in 0..triangles.len() {
        if !broken[seed] || seen[seed] {
            continue;
        }
        seen[seed] = true;
        let mut band = vec![seed];
        let mut stack = vec![seed];
        let (mut one_fragment, mut borders_intact) = (true, false);
        while let Some(t) = stack.pop() {
            for k in 0..3 {
                let Some(m) = neighbour(mesh, t, k) else {
                    continue;
                };
                if !broken[m] {
                    borders_intact = true;
                } else if !seen[m] {
                    seen[m] = true;
                    one_fragment &= label[m] == label[seed];
                    band.push(m);
                    stack.push(m);
                }
            }
        }
        if !one_fragment || !borders_intact {
            continue;
        }
        band.sort_unstable();
        let area: f64 = band.iter().map(|&t| elements.area[t]).sum();
        let centre = |t: usize| triangle_centroid(nodes, triangles[t]);
        let mut mean = [0.0; 2];
        for &t in &band {
            let c = centre(t);
            mean[0] += elements.area[t] * c[0] / area;
            mean[1] += elements.area[t] * c[1] / area;
        }
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for &t in &band {
            let c = centre(t);
            let (dx, dy) = (c[0] - mean[0], c[1] - mean[1]);
            sxx += elements.area[t] * dx * dx;
            syy += elements.area[t] * dy * dy;
            sxy += elements.area[t] * dx * dy;
        }
        // Elongated: the principal second moments of a band of length L and width w are in
        // the ratio (L/w)², so L ≥ 3w asks for a ratio of 9; a spot (ratio 1) or a ring of
        // crushed ice along the boundary (the ratio of the floe's own extents) is no crack.
        let half_sum = 0.5 * (sxx + syy);
        let root = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
        if half_sum + root < 9.0 * (half_sum - root) {
            continue;
        }
        let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let axis = [angle.cos(), angle.sin()];
        let along = |p: [f64; 2]| (p[0] - mean[0]) * axis[0] + (p[1] - mean[1]) * axis[1];
        let (lo, hi) = band
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
                let a = along(centre(t));
                (lo.min(a), hi.max(a))
            });
        let bin = 2.0 * (area / band.len() as f64).sqrt();
        let count = (((hi - lo) / bin).floor() as usize + 1).max(1);
        let mut bins = vec![([0.0; 2], 0.0); count];
        for &t in &band {
            let c = centre(t);
            let k = (((along(c) - lo) / bin) as usize).min(count - 1);
            let (sum, weight) = &mut bins[k];
            sum[0] += elements.area[t] * c[0];
            sum[1] += elements.area[t] * c[1];
            *weight += elements.area[t];
        }
        let mut points: Vec<[f64; 2]> = bins
            .iter()
            .filter(|(_, w)| *w > 0.0)
            .map(|(sum, w)| [sum[0] / w, sum[1] / w])
            .collect();
        if points.len() < 2 {
            continue;
        }
        // The ends moved along the axis to the outermost triangles of the band.
        let last = points.len() - 1;
        for (i, to) in [(0, lo), (last, hi)] {
            let shift = to - along(points[i]);
            points[i] = [
                points[i][0] + shift * axis[0],
                points[i][1] + shift * axis[1],
            ];
        }
        let f = label[seed];
        cracks.push(crack(points, false, [f, f]));
    }
    cracks
}
