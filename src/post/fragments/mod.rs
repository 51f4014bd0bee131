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
//! `internal.rs`).
//!
//! The entry point is [`fragments`] ([`fragment_count`] when only the number is needed),
//! then [`geojson()`] to write them. The files: `labels.rs` (the fragment of every triangle),
//! `outline.rs` (the fragments' rings and the interfaces between them), `simplify.rs`
//! (Douglas–Peucker on the shared chains), `internal.rs` (the cracks that stop inside a
//! fragment) and `geojson.rs`.

mod geojson;
mod internal;
mod labels;
mod outline;
mod simplify;
#[cfg(test)]
mod tests;

pub use geojson::geojson;

use crate::fem::Elements;
use crate::mesh::Mesh;
use internal::internal_cracks;
use labels::labels;
use outline::Outline;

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
