//! Into which pieces did a floe break? The fragments of a phase field `s` on a mesh, their
//! geometry (area, outline, second moments of area), their ice (thickness, mass), and the
//! cracks between them, as data and as GeoJSON.
//!
//! A triangle is broken when its smallest nodal `s` is below a threshold; the intact triangles
//! form connected components across shared edges; every broken triangle then joins the nearest
//! component (a breadth-first search over the neighbours, from all intact triangles at once),
//! so the fragments tile the floe exactly and the interfaces between them run along the middle
//! of the crack band by construction: the search splits the band evenly. A crack that does not
//! separate (it stops inside the floe, the intact ice connects around it) is no interface; it
//! is reported as a crack inside one fragment ([`Crack::fragments`] names that fragment twice)
//! when its band, a connected set of broken triangles all in one fragment, is elongated (see
//! `internal_cracks`).

use std::collections::BTreeMap;

use crate::fem::Elements;
use crate::mesh::Mesh;

/// How [`fragments`] reads a phase field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FragmentOptions {
    /// A triangle is broken when its smallest nodal s is below this. The default 0.5 is where
    /// the 1D profile s = 1 − exp(−|x|/2ℓ) is half-way: the middle of the crack band, so the
    /// band is split evenly between the pieces either side.
    pub phase_threshold: f64,
    /// Fragments smaller than this (m²) merge into the neighbour with which they share the
    /// longest boundary. The default 0.0 merges nothing; callers should pass a value for their
    /// mesh, e.g. [`FragmentOptions::for_mesh`].
    pub min_fragment_area: f64,
    /// When given (m), the outlines and crack polylines are simplified with Douglas–Peucker
    /// within this distance, each shared chain once, so neighbours still fit without gaps.
    /// Like any Douglas–Peucker, a tolerance beyond the fragments' size can make rings cross
    /// or collapse; keep it to a cell or two.
    pub simplify_tolerance: Option<f64>,
}

impl Default for FragmentOptions {
    /// Threshold 0.5, no merging, no simplification.
    fn default() -> FragmentOptions {
        FragmentOptions {
            phase_threshold: 0.5,
            min_fragment_area: 0.0,
            simplify_tolerance: None,
        }
    }
}

impl FragmentOptions {
    /// The defaults with `min_fragment_area` = (2·max(h, 2ℓ))² for cells of size `cell_size`
    /// h and the phase-field length `length_scale` ℓ (both m): at least four cells and
    /// (4ℓ)². Intact islands inside the crack band (a few cells, at most about the band's
    /// width 4ℓ across) are numerical, not pieces: a piece narrower than the band is damage
    /// throughout and cannot be resolved by the phase field anyway.
    pub fn for_mesh(cell_size: f64, length_scale: f64) -> FragmentOptions {
        let side = 2.0 * cell_size.max(2.0 * length_scale);
        FragmentOptions {
            min_fragment_area: side * side,
            ..FragmentOptions::default()
        }
    }
}

/// One piece of the floe.
#[derive(Debug, Clone, PartialEq)]
pub struct Fragment {
    /// Area, m².
    pub area: f64,
    /// Length of the outline `rings`, m (of the simplified rings when simplified).
    pub perimeter: f64,
    /// Centroid of the area, m.
    pub centroid: [f64; 2],
    /// ∫ (y − y_c)² dA about the centroid, m⁴ (bending about the x axis: b h³/12 for a
    /// rectangle of width b along x and height h along y).
    pub ixx: f64,
    /// ∫ (x − x_c)² dA about the centroid, m⁴.
    pub iyy: f64,
    /// ∫ (x − x_c)(y − y_c) dA about the centroid, m⁴.
    pub ixy: f64,
    /// ∫ h dA / area, m.
    pub mean_thickness: f64,
    /// The smallest nodal thickness of its triangles, m.
    pub min_thickness: f64,
    /// density × ∫ h dA, kg.
    pub mass: f64,
    /// The outline: first the outer boundary, counter-clockwise, then the holes, clockwise;
    /// not closed (the last point is not the first repeated). Rings may touch at a node. A
    /// fragment is edge-connected by construction, so it has one counter-clockwise ring;
    /// should one ever have several, the largest comes first and the others follow it,
    /// before the holes.
    pub rings: Vec<Vec<[f64; 2]>>,
}

/// An interface between two fragments, between junctions or floe-boundary ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Crack {
    /// The polyline, m; a closed interface (one fragment inside another) repeats its first
    /// point at the end.
    pub points: Vec<[f64; 2]>,
    /// Length of `points`, m.
    pub length: f64,
    /// First and last point, m.
    pub ends: [[f64; 2]; 2],
    /// Whether both ends are nodes of the floe's boundary (the crack runs across the floe).
    pub spans: bool,
    /// Mean orientation of the segments, degrees in [0, 180) counter-clockwise from the x
    /// axis: the doubled-angle average weighted by length, so 0° and 180° agree.
    pub orientation_deg: f64,
    /// The two fragments it separates, the lower index first; the same fragment twice for a
    /// crack that stops inside it and separates nothing.
    pub fragments: [usize; 2],
}

/// The fragments of a floe and the cracks between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Fragments {
    /// The fragment of each triangle.
    pub triangle_fragment: Vec<usize>,
    /// The fragments, numbered in the order of their lowest triangle.
    pub pieces: Vec<Fragment>,
    /// The interfaces between fragments.
    pub cracks: Vec<Crack>,
}

const UNSET: usize = usize::MAX;

/// The fragment of every triangle and the number of fragments: the first part of
/// [`fragments`], without the outlines and cracks.
fn labels(mesh: &Mesh, s: &[f64], options: &FragmentOptions) -> (Vec<usize>, usize) {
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

/// How many fragments [`fragments`] would find, without building their outlines: the cheap
/// test a fracture criterion asks after every iteration.
pub fn fragment_count(mesh: &Mesh, s: &[f64], options: &FragmentOptions) -> usize {
    labels(mesh, s, options).1
}

/// The fragments of the phase field `s` (one value per node) on `mesh`, with the thickness
/// integrals of `elements` and the ice `density` (kg/m³). Deterministic: the same input gives
/// the same numbering. A floe without any intact triangle is one fragment (per connected
/// part of the mesh).
pub fn fragments(
    mesh: &Mesh,
    elements: &Elements,
    s: &[f64],
    density: f64,
    options: &FragmentOptions,
) -> Fragments {
    let (label, count) = labels(mesh, s, options);
    let outline = Outline::new(mesh, &label, options.simplify_tolerance);

    let nodes = mesh.nodes();
    let mut pieces = Vec::with_capacity(count);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); count];
    for (t, &f) in label.iter().enumerate() {
        members[f].push(t);
    }
    for (f, triangles) in members.iter().enumerate() {
        let area: f64 = triangles.iter().map(|&t| elements.area[t]).sum();
        let volume: f64 = triangles
            .iter()
            .map(|&t| elements.thickness_integral[t])
            .sum();
        let mut first = [0.0; 2];
        for &t in triangles {
            let c = triangle_centroid(nodes, mesh.triangles()[t]);
            first[0] += elements.area[t] * c[0];
            first[1] += elements.area[t] * c[1];
        }
        let centroid = [first[0] / area, first[1] / area];
        // The closed forms for a triangle with vertices p_i relative to the centroid:
        // ∫ x y dA = A/12 (Σ x_i y_i + Σ x_i Σ y_i), and likewise for x² and y².
        let (mut ixx, mut iyy, mut ixy) = (0.0, 0.0, 0.0);
        for &t in triangles {
            let p =
                mesh.triangles()[t].map(|n| [nodes[n][0] - centroid[0], nodes[n][1] - centroid[1]]);
            let a = elements.area[t] / 12.0;
            let (sx, sy) = (p[0][0] + p[1][0] + p[2][0], p[0][1] + p[1][1] + p[2][1]);
            let moment = |u: usize, v: usize| {
                let own: f64 = p.iter().map(|q| q[u] * q[v]).sum();
                let sums = [sx, sy];
                a * (own + sums[u] * sums[v])
            };
            ixx += moment(1, 1);
            iyy += moment(0, 0);
            ixy += moment(0, 1);
        }
        let min_thickness = triangles
            .iter()
            .flat_map(|&t| mesh.triangles()[t])
            .map(|n| elements.nodal_thickness[n])
            .fold(f64::INFINITY, f64::min);
        let rings: Vec<Vec<[f64; 2]>> = outline.rings[f]
            .iter()
            .map(|ring| ring.iter().map(|&n| nodes[n]).collect())
            .collect();
        let perimeter = rings.iter().map(|r| polyline_length(r, true)).sum();
        pieces.push(Fragment {
            area,
            perimeter,
            centroid,
            ixx,
            iyy,
            ixy,
            mean_thickness: volume / area,
            min_thickness,
            mass: density * volume,
            rings,
        });
    }
    let mut cracks = outline.cracks(mesh, &label);
    cracks.extend(internal_cracks(mesh, elements, s, options, &label));
    Fragments {
        triangle_fragment: label,
        pieces,
        cracks,
    }
}

/// The GeoJSON FeatureCollection of `fragments` (RFC 7946): one Polygon per fragment, rings
/// closed and the outer one counter-clockwise, with its figures as properties (and `parent`,
/// when given, e.g. the floe's identity), then one LineString per crack.
pub fn geojson(fragments: &Fragments, parent: Option<&serde_json::Value>) -> serde_json::Value {
    use serde_json::{Value, json};
    let total: f64 = fragments.pieces.iter().map(|f| f.area).sum();
    let mut features = Vec::new();
    for (index, f) in fragments.pieces.iter().enumerate() {
        let rings: Vec<Value> = f
            .rings
            .iter()
            .map(|ring| {
                let mut closed: Vec<Value> = ring.iter().map(|p| json!(p)).collect();
                closed.push(json!(ring[0]));
                Value::Array(closed)
            })
            .collect();
        let mut properties = json!({
            "index": index,
            "area": f.area,
            "perimeter": f.perimeter,
            "centroid": f.centroid,
            "ixx": f.ixx,
            "iyy": f.iyy,
            "ixy": f.ixy,
            "mean_thickness": f.mean_thickness,
            "min_thickness": f.min_thickness,
            "mass": f.mass,
            "area_fraction": f.area / total,
        });
        if let Some(parent) = parent {
            properties["parent"] = parent.clone();
        }
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Polygon", "coordinates": rings },
            "properties": properties,
        }));
    }
    for c in &fragments.cracks {
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "LineString", "coordinates": c.points },
            "properties": {
                "length": c.length,
                "spans": c.spans,
                "orientation_deg": c.orientation_deg,
                "fragments": c.fragments,
            },
        }));
    }
    json!({ "type": "FeatureCollection", "features": features })
}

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
fn internal_cracks(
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

fn triangle_centroid(nodes: &[[f64; 2]], tri: [usize; 3]) -> [f64; 2] {
    let p = tri.map(|n| nodes[n]);
    [
        (p[0][0] + p[1][0] + p[2][0]) / 3.0,
        (p[0][1] + p[1][1] + p[2][1]) / 3.0,
    ]
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

fn polyline_length(points: &[[f64; 2]], closed: bool) -> f64 {
    let open: f64 = points.windows(2).map(|w| distance(w[0], w[1])).sum();
    match (closed, points.first(), points.last()) {
        (true, Some(&first), Some(&last)) => open + distance(last, first),
        _ => open,
    }
}

/// The triangle across edge k of triangle t, if it exists.
fn neighbour(mesh: &Mesh, t: usize, k: usize) -> Option<usize> {
    mesh.topology().neighbours[t][k]
}

/// Edge k of triangle t, directed as the counter-clockwise triangle runs (t on its left).
fn directed_edge(mesh: &Mesh, t: usize, k: usize) -> (usize, usize) {
    let tri = mesh.triangles()[t];
    (tri[(k + 1) % 3], tri[(k + 2) % 3])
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

/// The outlines of the fragments as node rings, and which nodes the simplification keeps.
struct Outline {
    /// Per fragment, its rings of node indices (outer first, then holes).
    rings: Vec<Vec<Vec<usize>>>,
    /// Per node, whether the (simplified) outlines and cracks keep it.
    kept: Vec<bool>,
}

impl Outline {
    fn new(mesh: &Mesh, label: &[usize], tolerance: Option<f64>) -> Outline {
        let nodes = mesh.nodes();
        let count = label.iter().max().map_or(0, |&l| l + 1);
        // The directed boundary edges of each fragment, its triangles on their left.
        let mut out: Vec<BTreeMap<usize, Vec<usize>>> = vec![BTreeMap::new(); count];
        for (t, &f) in label.iter().enumerate() {
            for k in 0..3 {
                if neighbour(mesh, t, k).is_none_or(|m| label[m] != f) {
                    let (a, b) = directed_edge(mesh, t, k);
                    out[f].entry(a).or_default().push(b);
                }
            }
        }
        let rings = out.into_iter().map(|o| rings_of(nodes, o)).collect();
        let kept = match tolerance {
            None => vec![true; nodes.len()],
            Some(tolerance) => simplified_nodes(mesh, label, tolerance),
        };
        let mut outline = Outline { rings, kept };
        for fragment in &mut outline.rings {
            for ring in fragment.iter_mut() {
                ring.retain(|&n| outline.kept[n]);
            }
        }
        outline
    }

    /// The interfaces between fragments as polylines between junctions or boundary ends.
    fn cracks(&self, mesh: &Mesh, label: &[usize]) -> Vec<Crack> {
        let nodes = mesh.nodes();
        let topology = mesh.topology();
        let mut on_boundary = vec![false; nodes.len()];
        for n in mesh.boundary_nodes() {
            on_boundary[n] = true;
        }
        // Interface edges: (edge, the two fragments); adjacency per node.
        let mut adjacency: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes.len()];
        let mut pair = vec![[UNSET; 2]; topology.edges.len()];
        for (t, &f) in label.iter().enumerate() {
            for k in 0..3 {
                if let Some(m) = neighbour(mesh, t, k)
                    && label[m] != f
                    && t < m
                {
                    let e = topology.triangle_edges[t][k];
                    let [a, b] = topology.edges[e];
                    pair[e] = [f.min(label[m]), f.max(label[m])];
                    adjacency[a].push((b, e));
                    adjacency[b].push((a, e));
                }
            }
        }
        for list in &mut adjacency {
            list.sort_unstable();
        }
        let is_end = |n: usize| adjacency[n].len() != 2 || on_boundary[n];
        let mut used = vec![false; topology.edges.len()];
        let mut cracks = Vec::new();
        // Open chains from the ends first, then the closed loops from their lowest node.
        for closed in [false, true] {
            for start in 0..nodes.len() {
                if !closed && !is_end(start) {
                    continue;
                }
                for i in 0..adjacency[start].len() {
                    let (mut at, e) = adjacency[start][i];
                    if used[e] {
                        continue;
                    }
                    used[e] = true;
                    let fragments = pair[e];
                    let mut chain = vec![start, at];
                    while at != start && !is_end(at) {
                        let Some(&(next, e)) = adjacency[at].iter().find(|&&(_, e)| !used[e])
                        else {
                            break;
                        };
                        used[e] = true;
                        chain.push(next);
                        at = next;
                    }
                    let last = chain.len() - 1;
                    let points: Vec<[f64; 2]> = chain
                        .iter()
                        .enumerate()
                        .filter(|&(i, &n)| i == 0 || i == last || self.kept[n])
                        .map(|(_, &n)| nodes[n])
                        .collect();
                    cracks.push(crack(
                        points,
                        on_boundary[start] && on_boundary[at],
                        fragments,
                    ));
                }
            }
        }
        cracks
    }
}

fn crack(points: Vec<[f64; 2]>, spans: bool, fragments: [usize; 2]) -> Crack {
    let (mut c, mut s) = (0.0, 0.0);
    for w in points.windows(2) {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        let length = dx.hypot(dy);
        let angle = dy.atan2(dx);
        c += length * (2.0 * angle).cos();
        s += length * (2.0 * angle).sin();
    }
    let orientation_deg = (0.5 * s.atan2(c).to_degrees()).rem_euclid(180.0);
    Crack {
        length: polyline_length(&points, false),
        ends: [points[0], points[points.len() - 1]],
        spans,
        orientation_deg: if orientation_deg >= 180.0 {
            0.0
        } else {
            orientation_deg
        },
        fragments,
        points,
    }
}

/// Twice the signed area of a node ring (positive: counter-clockwise), m².
fn twice_ring_area(nodes: &[[f64; 2]], ring: &[usize]) -> f64 {
    (0..ring.len())
        .map(|i| {
            let (p, q) = (nodes[ring[i]], nodes[ring[(i + 1) % ring.len()]]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum()
}

/// Chains a fragment's directed boundary edges (`out[a]` lists the b of each edge a → b) into
/// rings. Where the fragment touches itself at a node, the walk takes the outgoing edge first
/// clockwise from the way it came in: the one bounding the same wedge of the fragment, so
/// every ring is simple (rings may touch) and holes come out as separate clockwise rings.
fn rings_of(nodes: &[[f64; 2]], mut out: BTreeMap<usize, Vec<usize>>) -> Vec<Vec<usize>> {
    let mut rings = Vec::new();
    while let Some((&start, _)) = out.iter().find(|(_, v)| !v.is_empty()) {
        let first = out
            .get_mut(&start)
            .and_then(Vec::pop)
            .expect("a remaining edge");
        let mut ring = vec![start];
        let (mut from, mut at) = (start, first);
        loop {
            let back = {
                let (p, q) = (nodes[at], nodes[from]);
                (q[1] - p[1]).atan2(q[0] - p[0])
            };
            let clockwise_from_back = |b: usize| {
                let q = nodes[b];
                let angle = (q[1] - nodes[at][1]).atan2(q[0] - nodes[at][0]);
                let turn = (back - angle).rem_euclid(std::f64::consts::TAU);
                if turn == 0.0 {
                    std::f64::consts::TAU
                } else {
                    turn
                }
            };
            let candidates = out.get(&at).map_or(&[][..], Vec::as_slice);
            let best = candidates
                .iter()
                .enumerate()
                .min_by(|a, b| clockwise_from_back(*a.1).total_cmp(&clockwise_from_back(*b.1)))
                .map(|(i, &b)| (i, b));
            let closes = at == start
                && best.is_none_or(|(_, b)| clockwise_from_back(first) <= clockwise_from_back(b));
            if closes {
                break;
            }
            let Some((i, next)) = best else { break };
            out.get_mut(&at).expect("edges at the node").swap_remove(i);
            ring.push(at);
            from = at;
            at = next;
        }
        rings.push(ring);
    }
    // Outer (counter-clockwise) rings by decreasing area, then the holes.
    let mut keyed: Vec<(f64, Vec<usize>)> = rings
        .into_iter()
        .map(|r| (twice_ring_area(nodes, &r), r))
        .collect();
    keyed.sort_by(|a, b| {
        (b.0 > 0.0)
            .cmp(&(a.0 > 0.0))
            .then(b.0.abs().total_cmp(&a.0.abs()))
    });
    keyed.into_iter().map(|(_, r)| r).collect()
}

/// Which nodes the simplified outlines keep. The outline edges (floe boundary and interfaces
/// between fragments) form a graph; its junctions (nodes not of degree two, where three or
/// more fragments or the outside meet) and the corners of the floe's boundary are kept, and
/// each chain between them is simplified once by Douglas–Peucker within `tolerance`, so both
/// fragments either side see the same simplified chain. A closed chain without a junction
/// keeps its lowest node and the node farthest from it.
fn simplified_nodes(mesh: &Mesh, label: &[usize], tolerance: f64) -> Vec<bool> {
    let nodes = mesh.nodes();
    let topology = mesh.topology();
    let mut adjacency: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes.len()];
    for (t, &f) in label.iter().enumerate() {
        for k in 0..3 {
            let m = neighbour(mesh, t, k);
            if m.is_none_or(|m| label[m] != f && t < m) {
                let e = topology.triangle_edges[t][k];
                let [a, b] = topology.edges[e];
                adjacency[a].push((b, e));
                adjacency[b].push((a, e));
            }
        }
    }
    for list in &mut adjacency {
        list.sort_unstable();
    }
    let mut kept: Vec<bool> = adjacency
        .iter()
        .map(|a| !a.is_empty() && a.len() != 2)
        .collect();
    for ring in &topology.boundary_loops {
        for i in 0..ring.len() {
            let p = nodes[ring[(i + ring.len() - 1) % ring.len()]];
            let q = nodes[ring[i]];
            let r = nodes[ring[(i + 1) % ring.len()]];
            let (u, v) = ([q[0] - p[0], q[1] - p[1]], [r[0] - q[0], r[1] - q[1]]);
            let cross = u[0] * v[1] - u[1] * v[0];
            // Relative to the edge lengths, so that round-off in collinear nodes is no corner.
            if cross.abs() > 1e-9 * u[0].hypot(u[1]) * v[0].hypot(v[1]) {
                kept[ring[i]] = true;
            }
        }
    }
    let mut used = vec![false; topology.edges.len()];
    for closed in [false, true] {
        for start in 0..nodes.len() {
            if !closed && !kept[start] {
                continue;
            }
            for i in 0..adjacency[start].len() {
                let (mut at, e) = adjacency[start][i];
                if used[e] {
                    continue;
                }
                used[e] = true;
                let mut chain = vec![start, at];
                while at != start && !kept[at] {
                    let Some(&(next, e)) = adjacency[at].iter().find(|&&(_, e)| !used[e]) else {
                        break;
                    };
                    used[e] = true;
                    chain.push(next);
                    at = next;
                }
                if at == start {
                    // A closed chain: split it at the node farthest from its start.
                    kept[start] = true;
                    let far = (1..chain.len() - 1)
                        .max_by(|&a, &b| {
                            distance(nodes[start], nodes[chain[a]])
                                .total_cmp(&distance(nodes[start], nodes[chain[b]]))
                        })
                        .unwrap_or(0);
                    kept[chain[far]] = true;
                    douglas_peucker(nodes, &chain[..=far], tolerance, &mut kept);
                    douglas_peucker(nodes, &chain[far..], tolerance, &mut kept);
                    // A ring needs a third node to enclose area: the one farthest off the
                    // line from the start to the far node.
                    if chain.iter().filter(|&&n| kept[n]).count() < 4 {
                        let (a, b) = (nodes[start], nodes[chain[far]]);
                        let off = |n: usize| {
                            let p = nodes[n];
                            ((p[0] - a[0]) * (b[1] - a[1]) - (p[1] - a[1]) * (b[0] - a[0])).abs()
                        };
                        if let Some(&third) = chain[1..chain.len() - 1]
                            .iter()
                            .max_by(|&&m, &&n| off(m).total_cmp(&off(n)))
                        {
                            kept[third] = true;
                        }
                    }
                } else {
                    douglas_peucker(nodes, &chain, tolerance, &mut kept);
                }
            }
        }
    }
    kept
}

/// Marks in `kept` the nodes of `chain` that Douglas–Peucker keeps within `tolerance` (m);
/// the chain's ends are kept.
fn douglas_peucker(nodes: &[[f64; 2]], chain: &[usize], tolerance: f64, kept: &mut [bool]) {
    let (first, last) = (chain[0], chain[chain.len() - 1]);
    kept[first] = true;
    kept[last] = true;
    let mut stack = vec![(0, chain.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let (a, b) = (nodes[chain[i]], nodes[chain[j]]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let length = dx.hypot(dy);
        let off = |p: [f64; 2]| {
            if length == 0.0 {
                distance(a, p)
            } else {
                ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / length
            }
        };
        let (far, d) = (i + 1..j)
            .map(|k| (k, off(nodes[chain[k]])))
            .fold((i, -1.0), |best, c| if c.1 > best.1 { c } else { best });
        if d > tolerance {
            kept[chain[far]] = true;
            stack.push((i, far));
            stack.push((far, j));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Diagonal;
    use crate::physics::material::ICE_DENSITY;
    use crate::physics::thickness::Thickness;

    /// The paper's kind of mesh: 200 m × 100 m in 5 m squares.
    fn floe() -> (Mesh, Elements) {
        let mesh = Mesh::rectangle(200.0, 100.0, 40, 20, Diagonal::Right);
        let elements = Elements::new(&mesh, &Thickness::uniform(1.0));
        (mesh, elements)
    }

    /// The 1D optimal profile with ℓ = 1 m at distance `d` from the crack.
    fn profile(d: f64) -> f64 {
        1.0 - (-d.abs() / 2.0).exp()
    }

    fn field(mesh: &Mesh, f: impl Fn([f64; 2]) -> f64) -> Vec<f64> {
        mesh.nodes().iter().map(|&x| f(x)).collect()
    }

    fn split(s: &[f64], options: &FragmentOptions) -> Fragments {
        let (mesh, elements) = floe();
        fragments(&mesh, &elements, s, ICE_DENSITY, options)
    }

    fn total_area(f: &Fragments) -> f64 {
        f.pieces.iter().map(|p| p.area).sum()
    }

    #[test]
    fn a_vertical_crack_splits_the_floe_in_two_halves() {
        let (mesh, _) = floe();
        let s = field(&mesh, |x| profile(x[0] - 100.0));
        let f = split(&s, &FragmentOptions::default());
        assert_eq!(f.pieces.len(), 2);
        // The band is split evenly, to within one cell column (5 m × 100 m).
        for piece in &f.pieces {
            assert!((piece.area - 10_000.0).abs() <= 500.0, "{}", piece.area);
        }
        // The fragments tile the floe: only round-off in summing 1600 cell areas.
        assert!((total_area(&f) - 20_000.0).abs() <= 1e-12 * 20_000.0);
        assert_eq!(f.cracks.len(), 1);
        let crack = &f.cracks[0];
        assert!(crack.spans);
        assert_eq!(crack.fragments, [0, 1]);
        // Within a cell: the interface is a staircase at worst.
        assert!((crack.length - 100.0).abs() <= 5.0, "{}", crack.length);
        // A few degrees: one cell of sideways step over the 100 m crack is about 3°.
        assert!(
            (crack.orientation_deg - 90.0).abs() <= 3.0,
            "{}",
            crack.orientation_deg
        );
        // Uniform 1 m ice: mean and smallest thickness are 1 m, the mass ρ·A·1 m.
        for piece in &f.pieces {
            assert!((piece.mean_thickness - 1.0).abs() < 1e-12);
            assert!((piece.min_thickness - 1.0).abs() < 1e-12);
            assert!((piece.mass - ICE_DENSITY * piece.area).abs() < 1e-9 * piece.mass);
            assert_eq!(piece.rings.len(), 1);
        }
    }

    #[test]
    fn an_intact_floe_is_one_fragment_with_the_moments_of_a_rectangle() {
        let (mesh, _) = floe();
        let f = split(&vec![1.0; mesh.node_count()], &FragmentOptions::default());
        assert_eq!(f.pieces.len(), 1);
        assert!(f.cracks.is_empty());
        let p = &f.pieces[0];
        // Exact closed forms on exactly representable coordinates: round-off only.
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(p.area, 20_000.0) < 1e-12);
        assert!(rel(p.centroid[0], 100.0) < 1e-12 && rel(p.centroid[1], 50.0) < 1e-12);
        assert!(
            rel(p.ixx, 200.0 * 100f64.powi(3) / 12.0) < 1e-12,
            "{}",
            p.ixx
        );
        assert!(
            rel(p.iyy, 100.0 * 200f64.powi(3) / 12.0) < 1e-12,
            "{}",
            p.iyy
        );
        assert!(p.ixy.abs() < 1e-12 * p.ixx);
        assert!(rel(p.perimeter, 600.0) < 1e-12);
        assert!(
            twice_area(&p.rings[0]) > 0.0,
            "the outer ring runs counter-clockwise"
        );
    }

    fn twice_area(ring: &[[f64; 2]]) -> f64 {
        (0..ring.len())
            .map(|i| {
                let (p, q) = (ring[i], ring[(i + 1) % ring.len()]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum()
    }

    #[test]
    fn crossing_cracks_give_four_fragments() {
        let (mesh, _) = floe();
        let s = field(&mesh, |x| profile(x[0] - 100.0).min(profile(x[1] - 50.0)));
        let f = split(&s, &FragmentOptions::default());
        assert_eq!(f.pieces.len(), 4);
        // Each quarter 100 m × 50 m, to within a cell row and a cell column.
        for p in &f.pieces {
            assert!(
                (p.area - 5_000.0).abs() <= 5.0 * 100.0 + 5.0 * 50.0,
                "{}",
                p.area
            );
        }
        assert!((total_area(&f) - 20_000.0).abs() <= 1e-12 * 20_000.0);
        // Four arms from the crossing to the boundary, none spanning: each ends at a junction.
        // The lowest-index tie-break gives the crossing's cells to one quarter, so the
        // four-fold junction may resolve into two three-fold ones joined by a short
        // interface between opposite quarters: four or five cracks.
        let on_boundary =
            |p: [f64; 2]| p[0] == 0.0 || p[0] == 200.0 || p[1] == 0.0 || p[1] == 100.0;
        let arms = f
            .cracks
            .iter()
            .filter(|c| c.ends.iter().any(|&p| on_boundary(p)));
        assert_eq!(arms.count(), 4);
        assert!((4..=5).contains(&f.cracks.len()), "{}", f.cracks.len());
        assert!(f.cracks.iter().all(|c| !c.spans));
        // 200 m + 100 m of crack; each of the ≤ 4 steps around the crossing adds at most a
        // cell (5 m).
        let length: f64 = f.cracks.iter().map(|c| c.length).sum();
        assert!((length - 300.0).abs() <= 20.0, "{length}");
    }

    #[test]
    fn a_crack_that_stops_inside_the_floe_separates_nothing() {
        let (mesh, _) = floe();
        let s = field(&mesh, |x| {
            if (30.0..=70.0).contains(&x[1]) {
                profile(x[0] - 100.0)
            } else {
                1.0
            }
        });
        let f = split(&s, &FragmentOptions::default());
        // The intact ice connects around the crack's ends: one piece, and no interface, but
        // one crack inside the piece along x = 100 m, 30 m < y < 70 m.
        assert_eq!(f.pieces.len(), 1);
        assert!((f.pieces[0].area - 20_000.0).abs() <= 1e-12 * 20_000.0);
        assert_eq!(f.cracks.len(), 1, "{:?}", f.cracks);
        let c = &f.cracks[0];
        assert!(!c.spans);
        assert_eq!(c.fragments, [0, 0]);
        // The broken triangles touch the crack's nodes, so the band reaches one 5 m cell past
        // each tip and its outermost centroids lie within that cell: the length is the true
        // 40 m plus at most a cell at each end. The centre line is the line x = 100 m (the
        // band is symmetric about it up to the diagonals' direction, a third of a cell), so
        // over its 40 m or more it leans by at most atan(2 · 5/3 / 40) ≈ 4.8°.
        assert!((40.0..=50.0).contains(&c.length), "{}", c.length);
        assert!(
            (c.orientation_deg - 90.0).abs() < 4.8,
            "{}",
            c.orientation_deg
        );
        for p in &c.points {
            assert!((p[0] - 100.0).abs() <= 5.0 / 3.0, "{p:?}");
        }
        // A damaged spot as wide as it is long is no crack.
        let spot = field(&mesh, |x| {
            if (x[0] - 100.0).abs() <= 5.0 && (x[1] - 50.0).abs() <= 5.0 {
                0.0
            } else {
                1.0
            }
        });
        assert!(split(&spot, &FragmentOptions::default()).cracks.is_empty());
    }

    /// A broken band 80 m < x < 120 m with an intact 10 m × 10 m island in its middle.
    fn band_with_island(mesh: &Mesh) -> Vec<f64> {
        field(mesh, |x| {
            let island = (x[0] - 100.0).abs() <= 5.0 && (x[1] - 50.0).abs() <= 5.0;
            if (x[0] - 100.0).abs() < 20.0 && !island {
                0.0
            } else {
                1.0
            }
        })
    }

    #[test]
    fn an_island_in_the_crack_band_merges_away() {
        let (mesh, _) = floe();
        let s = band_with_island(&mesh);
        let unmerged = split(&s, &FragmentOptions::default());
        assert_eq!(unmerged.pieces.len(), 3);
        let island = unmerged
            .pieces
            .iter()
            .map(|p| p.area)
            .fold(f64::INFINITY, f64::min);
        // The island's share of the band is far below half the floe.
        assert!(island < 2_000.0, "{island}");
        let options = FragmentOptions {
            min_fragment_area: 2_000.0,
            ..FragmentOptions::default()
        };
        let merged = split(&s, &options);
        assert_eq!(merged.pieces.len(), 2);
        assert!((total_area(&merged) - 20_000.0).abs() <= 1e-12 * 20_000.0);
        assert_eq!(merged.cracks.len(), 1);
        // The mesh-derived threshold for 5 m cells and ℓ = 1 m: (2·max(5, 2·1))² m².
        assert_eq!(FragmentOptions::for_mesh(5.0, 1.0).min_fragment_area, 100.0);
    }

    /// A directed ring segment, its points' coordinates as bits (compared exactly).
    type Segment = [[u64; 2]; 2];

    /// The node sequences along which the rings of fragments `a` and `b` touch, as directed
    /// segments: those of `a` must be those of `b` reversed.
    fn shared_segments(f: &Fragments, a: usize, b: usize) -> (Vec<Segment>, Vec<Segment>) {
        let segments = |p: usize| -> Vec<Segment> {
            f.pieces[p]
                .rings
                .iter()
                .flat_map(|r| (0..r.len()).map(move |i| [r[i], r[(i + 1) % r.len()]]))
                .map(|[p, q]| [p.map(f64::to_bits), q.map(f64::to_bits)])
                .collect()
        };
        let (sa, sb) = (segments(a), segments(b));
        let mut ab: Vec<_> = sa
            .iter()
            .filter(|s| sb.contains(&[s[1], s[0]]))
            .copied()
            .collect();
        let mut ba: Vec<_> = sb
            .iter()
            .filter(|s| sa.contains(&[s[1], s[0]]))
            .map(|s| [s[1], s[0]])
            .collect();
        ab.sort_unstable();
        ba.sort_unstable();
        (ab, ba)
    }

    #[test]
    fn neighbours_share_their_edges_with_and_without_simplification() {
        let (mesh, _) = floe();
        // A slanted crack, a staircase on the mesh, that the simplification straightens.
        let s = field(&mesh, |x| profile(x[0] - 80.0 - 0.4 * x[1]));
        for tolerance in [None, Some(6.0)] {
            let options = FragmentOptions {
                simplify_tolerance: tolerance,
                ..FragmentOptions::default()
            };
            let f = split(&s, &options);
            assert_eq!(f.pieces.len(), 2);
            let (ab, ba) = shared_segments(&f, 0, 1);
            assert!(!ab.is_empty());
            assert_eq!(ab, ba);
            // Every crack point is a corner of both rings.
            let crack = &f.cracks[0];
            for p in &crack.points {
                for piece in &f.pieces {
                    assert!(piece.rings[0].contains(p));
                }
            }
            // The shared chain covers the whole crack: the number of segments matches.
            assert_eq!(ab.len(), crack.points.len() - 1);
            if tolerance.is_some() {
                // Within 6 m of a straight 100 m × 40 m diagonal: its length √(100²+40²)
                // to within two tolerances of lateral wandering.
                let straight = 100f64.hypot(40.0);
                assert!((crack.length - straight).abs() < 12.0, "{}", crack.length);
                // tan⁻¹(100/40) = 68.2°, within a few degrees.
                assert!(
                    (crack.orientation_deg - 68.2).abs() < 5.0,
                    "{}",
                    crack.orientation_deg
                );
                assert!(f.pieces[0].rings[0].len() < 12);
            }
        }
    }

    #[test]
    fn geojson_parses_back_with_closed_rings() {
        let (mesh, _) = floe();
        let s = field(&mesh, |x| profile(x[0] - 100.0).min(profile(x[1] - 50.0)));
        let f = split(&s, &FragmentOptions::default());
        let parent = serde_json::json!("floe-7");
        let text = serde_json::to_string(&geojson(&f, Some(&parent))).expect("serialisable");
        let back: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
        assert_eq!(back["type"], "FeatureCollection");
        let features = back["features"].as_array().expect("features");
        assert_eq!(features.len(), f.pieces.len() + f.cracks.len());
        let mut fraction = 0.0;
        for feature in &features[..f.pieces.len()] {
            assert_eq!(feature["geometry"]["type"], "Polygon");
            assert_eq!(feature["properties"]["parent"], "floe-7");
            fraction += feature["properties"]["area_fraction"]
                .as_f64()
                .expect("a number");
            for ring in feature["geometry"]["coordinates"]
                .as_array()
                .expect("rings")
            {
                let points = ring.as_array().expect("points");
                assert!(points.len() >= 4);
                assert_eq!(points[0], points[points.len() - 1]);
            }
        }
        // The area fractions of a tiling sum to one, up to round-off.
        assert!((fraction - 1.0).abs() < 1e-12);
        for feature in &features[f.pieces.len()..] {
            assert_eq!(feature["geometry"]["type"], "LineString");
            assert!(feature["properties"]["length"].as_f64().expect("a length") > 0.0);
        }
    }

    #[test]
    fn the_numbering_is_deterministic() {
        let (mesh, _) = floe();
        let s = band_with_island(&mesh);
        let a = split(&s, &FragmentOptions::default());
        let b = split(&s, &FragmentOptions::default());
        assert_eq!(a, b);
    }

    #[test]
    fn a_closed_crack_cuts_out_a_disc_and_leaves_a_hole() {
        let (mesh, _) = floe();
        // ℓ = 5 m, one cell: a curved crack off the grid lines needs ℓ ≳ h for its band
        // (s < 0.5 within 2ℓ ln 2 of the circle) to be a closed chain of triangles.
        let s = field(&mesh, |x| {
            let d = (x[0] - 100.0).hypot(x[1] - 50.0) - 30.0;
            1.0 - (-d.abs() / 10.0).exp()
        });
        for tolerance in [None, Some(2.0)] {
            let options = FragmentOptions {
                simplify_tolerance: tolerance,
                ..FragmentOptions::default()
            };
            let f = split(&s, &options);
            assert_eq!(f.pieces.len(), 2);
            // The outside comes first (its lowest triangle is at the origin).
            let (outside, disc) = (&f.pieces[0], &f.pieces[1]);
            assert_eq!(outside.rings.len(), 2);
            assert_eq!(disc.rings.len(), 1);
            assert!(twice_area(&outside.rings[0]) > 0.0);
            assert!(
                twice_area(&outside.rings[1]) < 0.0,
                "the hole runs clockwise"
            );
            assert!(twice_area(&disc.rings[0]) > 0.0);
            // π·30² to within a ring of cells (2π·30 m × 5 m) around the circle: where in
            // the band the interface runs is decided cell by cell.
            let disc_area = std::f64::consts::PI * 900.0;
            assert!((disc.area - disc_area).abs() < 2.0 * std::f64::consts::PI * 30.0 * 5.0);
            assert!((total_area(&f) - 20_000.0).abs() <= 1e-12 * 20_000.0);
            // One closed interface, not reaching the boundary.
            assert_eq!(f.cracks.len(), 1);
            let crack = &f.cracks[0];
            assert!(!crack.spans);
            assert_eq!(crack.ends[0], crack.ends[1]);
            let (ab, ba) = shared_segments(&f, 0, 1);
            assert_eq!(ab, ba);
            assert_eq!(ab.len(), crack.points.len() - 1);
        }
    }
}
