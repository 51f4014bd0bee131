//! Rasterising P1 fields on any triangle mesh: each pixel's triangle and barycentric
//! coordinates, found once per picture ([`Raster`]), and the geometry helpers of the
//! pictures (bounding boxes, clipping).

use crate::mesh::Mesh;

/// For every pixel of a picture of a rectangle of the plane, the triangle of a mesh that
/// covers the pixel's centre and the centre's barycentric coordinates in it.
///
/// Sampling a P1 field through these coordinates reproduces it exactly at the pixel centres
/// (P1 is linear on each triangle). Pixels whose centre no triangle covers stay empty, so a
/// floe of any shape is drawn with its outline.
#[derive(Debug, Clone)]
pub struct Raster {
    width_px: usize,
    height_px: usize,
    origin: [f64; 2],
    size: [f64; 2],
    cover: Vec<Option<(usize, [f64; 3])>>,
}

impl Raster {
    /// The raster of the rectangle with lower-left corner `origin` and side lengths `size`
    /// (m), `width_px` × `height_px` pixels, row 0 at the top (image order).
    pub fn new(
        mesh: &Mesh,
        origin: [f64; 2],
        size: [f64; 2],
        width_px: usize,
        height_px: usize,
    ) -> Raster {
        let mut raster = Raster {
            width_px,
            height_px,
            origin,
            size,
            cover: vec![None; width_px * height_px],
        };
        if width_px == 0 || height_px == 0 {
            return raster;
        }
        let dx = size[0] / width_px as f64;
        let dy = size[1] / height_px as f64;
        // Pixel column i has its centre at x = origin + (i + ½)dx, so the columns whose
        // centres can lie in [lo, hi] are ceil(lo/dx − ½) ..= floor(hi/dx − ½).
        let span = |lo: f64, hi: f64, o: f64, d: f64, n: usize| {
            let first = ((lo - o) / d - 0.5).ceil().max(0.0) as usize;
            let last = ((hi - o) / d - 0.5).floor();
            if last < 0.0 {
                return first..first;
            }
            first..(last as usize + 1).min(n)
        };
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let p = tri.map(|n| mesh.nodes()[n]);
            let (xmin, xmax) = (
                p[0][0].min(p[1][0]).min(p[2][0]),
                p[0][0].max(p[1][0]).max(p[2][0]),
            );
            let (ymin, ymax) = (
                p[0][1].min(p[1][1]).min(p[2][1]),
                p[0][1].max(p[1][1]).max(p[2][1]),
            );
            // Rows count from the top: y = origin + size − (j + ½)dy.
            let top = origin[1] + size[1];
            let rows = span(top - ymax, top - ymin, 0.0, dy, height_px);
            for i in span(xmin, xmax, origin[0], dx, width_px) {
                for j in rows.clone() {
                    let cell = &mut raster.cover[j * width_px + i];
                    if cell.is_some() {
                        continue;
                    }
                    let x = [
                        origin[0] + (i as f64 + 0.5) * dx,
                        top - (j as f64 + 0.5) * dy,
                    ];
                    let b = barycentric(p, x);
                    // Centres on a shared edge belong to whichever triangle comes first;
                    // the tolerance only keeps them from falling through both.
                    if b.iter().all(|&c| c >= -1e-12) {
                        *cell = Some((t, b));
                    }
                }
            }
        }
        raster
    }

    /// The raster of a mesh's bounding box.
    pub fn of_mesh(mesh: &Mesh, width_px: usize, height_px: usize) -> Raster {
        let (origin, size) = bounding_box(mesh);
        Raster::new(mesh, origin, size, width_px, height_px)
    }

    /// Width and height in pixels.
    pub fn dimensions(&self) -> (usize, usize) {
        (self.width_px, self.height_px)
    }

    /// The centre of pixel (column `i`, row `j` from the top), m.
    pub fn pixel_centre(&self, i: usize, j: usize) -> [f64; 2] {
        let dx = self.size[0] / self.width_px as f64;
        let dy = self.size[1] / self.height_px as f64;
        [
            self.origin[0] + (i as f64 + 0.5) * dx,
            self.origin[1] + self.size[1] - (j as f64 + 0.5) * dy,
        ]
    }

    /// The P1 field with nodal values `nodal` at the centre of pixel (`i`, `j`); `None` off
    /// the mesh.
    pub fn value(&self, mesh: &Mesh, nodal: &[f64], i: usize, j: usize) -> Option<f64> {
        self.cover[j * self.width_px + i].map(|(t, b)| {
            let n = mesh.triangles()[t];
            b[0] * nodal[n[0]] + b[1] * nodal[n[1]] + b[2] * nodal[n[2]]
        })
    }

    /// A nodal vector field stored interleaved (v1, v2 per node), at the centre of pixel
    /// (`i`, `j`).
    pub fn vector(&self, mesh: &Mesh, interleaved: &[f64], i: usize, j: usize) -> Option<[f64; 2]> {
        self.cover[j * self.width_px + i].map(|(t, b)| {
            let n = mesh.triangles()[t];
            let c = |k: usize| {
                b[0] * interleaved[2 * n[0] + k]
                    + b[1] * interleaved[2 * n[1] + k]
                    + b[2] * interleaved[2 * n[2] + k]
            };
            [c(0), c(1)]
        })
    }
}

/// Barycentric coordinates of `x` in the triangle `p`.
pub(crate) fn barycentric(p: [[f64; 2]; 3], x: [f64; 2]) -> [f64; 3] {
    let det = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
    let b1 =
        ((x[0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (x[1] - p[0][1])) / det;
    let b2 =
        ((p[1][0] - p[0][0]) * (x[1] - p[0][1]) - (x[0] - p[0][0]) * (p[1][1] - p[0][1])) / det;
    [1.0 - b1 - b2, b1, b2]
}

/// Lower-left corner and side lengths of the mesh's bounding box, m.
pub(crate) fn bounding_box(mesh: &Mesh) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in mesh.nodes() {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if mesh.nodes().is_empty() {
        return ([0.0; 2], [1.0; 2]);
    }
    (lo, [hi[0] - lo[0], hi[1] - lo[1]])
}

/// The part of the segment a–b inside the box `origin` + `size` (Liang–Barsky), if any.
pub(crate) fn clip_segment(
    a: [f64; 2],
    b: [f64; 2],
    origin: [f64; 2],
    size: [f64; 2],
) -> Option<([f64; 2], [f64; 2])> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for c in 0..2 {
        let (lo, hi) = (origin[c], origin[c] + size[c]);
        if d[c] == 0.0 {
            if a[c] < lo || a[c] > hi {
                return None;
            }
            continue;
        }
        let (mut u, mut v) = ((lo - a[c]) / d[c], (hi - a[c]) / d[c]);
        if u > v {
            std::mem::swap(&mut u, &mut v);
        }
        t0 = t0.max(u);
        t1 = t1.min(v);
    }
    (t0 <= t1).then(|| {
        (
            [a[0] + t0 * d[0], a[1] + t0 * d[1]],
            [a[0] + t1 * d[0], a[1] + t1 * d[1]],
        )
    })
}
