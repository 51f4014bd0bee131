//! The fragment of every triangle: the intact components, every broken triangle joined to
//! the nearest one, small fragments merged into a neighbour, labels renumbered.

use super::{FragmentOptions, directed_edge, distance, neighbour};
use crate::mesh::Mesh;
use std::collections::BTreeMap;

pub(super) const UNSET: usize = usize::MAX;

/// The fragment of every triangle and the number of fragments: the first part of
/// [`fragments`], without the outlines and cracks.
///
/// [`fragments`]: super::fragments
pub(super) fn labels(mesh: &Mesh, s: &[f64], options: &FragmentOptions) -> (Vec<usize>, usize) {
    let broken: Vec<bool> = mesh
        .triangles()
        .iter()
        .map(|tri| tri.iter().any(|&n| s[n] < options.phase_threshold))
        .collect();
    let (mut label, count) = nearest_components(mesh, &broken);
    merge_small(mesh, &mut label, count, options.min_fragment_area);
    let count = renumber(&mut label);
    (label, count)
}

/// The intact components, then every broken triangle labelled with the component nearest to
/// it in steps across edges (ties: the lowest component); triangles no search reaches (parts
/// of the mesh without intact ice) get one label per connected part. Returns the labels and
/// their number.
fn nearest_components(mesh: &Mesh, broken: &[bool]) -> (Vec<usize>, usize) {
    let n = broken.len();
    let mut label = vec![UNSET; n];
    let mut count = 0;
    let mut flood = |label: &mut Vec<usize>, seed: usize, within: &dyn Fn(usize) -> bool| {
        label[seed] = count;
        let mut stack = vec![seed];
        while let Some(t) = stack.pop() {
            for k in 0..3 {
                if let Some(m) = neighbour(mesh, t, k)
                    && label[m] == UNSET
                    && within(m)
                {
                    label[m] = count;
                    stack.push(m);
                }
            }
        }
        count += 1;
    };
    for t in 0..n {
        if !broken[t] && label[t] == UNSET {
            flood(&mut label, t, &|m| !broken[m]);
        }
    }
    // Level by level, so that a triangle reached by several components in the same step can
    // take the lowest of them.
    let mut level = vec![usize::MAX; n];
    let mut frontier: Vec<usize> = (0..n).filter(|&t| !broken[t]).collect();
    for &t in &frontier {
        level[t] = 0;
    }
    let mut depth = 0;
    while !frontier.is_empty() {
        let mut next = Vec::new();
        for &t in &frontier {
            for k in 0..3 {
                if let Some(m) = neighbour(mesh, t, k) {
                    if level[m] == usize::MAX {
                        level[m] = depth + 1;
                        label[m] = label[t];
                        next.push(m);
                    } else if level[m] == depth + 1 && label[t] < label[m] {
                        label[m] = label[t];
                    }
                }
            }
        }
        next.sort_unstable();
        frontier = next;
        depth += 1;
    }
    for t in 0..n {
        if label[t] == UNSET {
            flood(&mut label, t, &|_| true);
        }
    }
    (label, count)
}

/// Merges every label whose area is below `min_area`, smallest first, into the neighbouring
/// label with which it shares the longest boundary (ties: the lowest label), until none is
/// small; a small label without neighbours stays.
fn merge_small(mesh: &Mesh, label: &mut [usize], count: usize, min_area: f64) {
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); count];
    for (t, &l) in label.iter().enumerate() {
        members[l].push(t);
    }
    let mut area: Vec<f64> = members
        .iter()
        .map(|ts| ts.iter().map(|&t| mesh.triangle_area(t)).sum())
        .collect();
    let mut settled = vec![false; count];
    loop {
        let small = (0..count)
            .filter(|&l| !settled[l] && !members[l].is_empty() && area[l] < min_area)
            .min_by(|&a, &b| area[a].total_cmp(&area[b]).then(a.cmp(&b)));
        let Some(small) = small else { break };
        let mut shared: BTreeMap<usize, f64> = BTreeMap::new();
        for &t in &members[small] {
            for k in 0..3 {
                if let Some(m) = neighbour(mesh, t, k)
                    && label[m] != small
                {
                    let (a, b) = directed_edge(mesh, t, k);
                    *shared.entry(label[m]).or_default() +=
                        distance(mesh.nodes()[a], mesh.nodes()[b]);
                }
            }
        }
        let mut target: Option<(usize, f64)> = None;
        for (&l, &length) in &shared {
            if target.is_none_or(|(_, best)| length > best) {
                target = Some((l, length));
            }
        }
        let Some((target, _)) = target else {
            settled[small] = true;
            continue;
        };
        let moved = std::mem::take(&mut members[small]);
        for &t in &moved {
            label[t] = target;
        }
        members[target].extend(moved);
        area[target] += area[small];
        area[small] = 0.0;
    }
}

/// Renumbers the labels 0, 1, … in the order of their lowest triangle; returns their number.
fn renumber(label: &mut [usize]) -> usize {
    let mut map: BTreeMap<usize, usize> = BTreeMap::new();
    for l in label.iter_mut() {
        let next = map.len();
        *l = *map.entry(*l).or_insert(next);
    }
    map.len()
}
