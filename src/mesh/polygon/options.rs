//! How to mesh a polygon ([`MeshOptions`], with its [`RefinementZone`]s and the size field
//! they make), what meshing made ([`MeshReport`]) and why it may fail
//! ([`PolygonMeshError`]).

use super::length;
use crate::geometry::{Point, distance_to_segment};
use crate::mesh::MeshError;

/// A region in which cells are at most [`MeshOptions::fine_cell_size`]: thin ice, a load
/// point, a notch. Cells grow away from it at [`MeshOptions::grading`].
#[derive(Debug, Clone, PartialEq)]
pub enum RefinementZone {
    /// Every point within `half_width` m of the segment from `from` to `to` (m).
    Segment {
        from: Point,
        to: Point,
        half_width: f64,
    },
    /// Every point within `radius` m of `centre` (m).
    Disc { centre: Point, radius: f64 },
}

impl RefinementZone {
    /// The band of half-width `half_width` m about the segment from `from` to `to`.
    pub fn segment(from: Point, to: Point, half_width: f64) -> RefinementZone {
        RefinementZone::Segment {
            from,
            to,
            half_width,
        }
    }

    /// The disc of `radius` m about `centre`.
    pub fn disc(centre: Point, radius: f64) -> RefinementZone {
        RefinementZone::Disc { centre, radius }
    }

    /// The distance from `p` to the zone, m (0 inside it).
    pub fn distance(&self, p: Point) -> f64 {
        match *self {
            RefinementZone::Segment {
                from,
                to,
                half_width,
            } => (distance_to_segment(p, from, to) - half_width).max(0.0),
            RefinementZone::Disc { centre, radius } => (length(p, centre) - radius).max(0.0),
        }
    }

    fn is_valid(&self) -> bool {
        let finite = |p: Point| p[0].is_finite() && p[1].is_finite();
        match *self {
            RefinementZone::Segment {
                from,
                to,
                half_width,
            } => finite(from) && finite(to) && half_width.is_finite() && half_width >= 0.0,
            RefinementZone::Disc { centre, radius } => {
                finite(centre) && radius.is_finite() && radius >= 0.0
            }
        }
    }
}

/// How to mesh a polygon. Sizes are longest triangle edges, m.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshOptions {
    /// The largest cell, used away from refinement zones, m.
    pub cell_size: f64,
    /// The smallest angle spade's refinement keeps, degrees (it may not go above about 34°).
    pub min_angle_deg: f64,
    /// The cell size inside the refinement zones, m (needed when there are zones).
    pub fine_cell_size: Option<f64>,
    /// Where cells are at most `fine_cell_size`.
    pub refine_near: Vec<RefinementZone>,
    /// How fast cells grow away from a zone: metres of cell size per metre of distance.
    pub grading: f64,
    /// The most nodes the mesh may have; meshing stops with an error beyond it.
    pub max_nodes: usize,
}

impl Default for MeshOptions {
    /// 5 m cells (the paper's 200 × 200 mesh of a 1 km floe), 25° angles, no refinement
    /// zones, grading 0.3, at most five million nodes.
    fn default() -> Self {
        MeshOptions {
            cell_size: 5.0,
            min_angle_deg: 25.0,
            fine_cell_size: None,
            refine_near: Vec::new(),
            grading: 0.3,
            max_nodes: 5_000_000,
        }
    }
}

impl MeshOptions {
    /// The target cell size at distance `d` m from the nearest zone (see the module doc).
    pub(super) fn size_at_distance(&self, d: f64) -> f64 {
        match (self.fine_cell_size, self.refine_near.is_empty()) {
            (Some(fine), false) => self.cell_size.min(fine + self.grading * d),
            _ => self.cell_size,
        }
    }

    pub(super) fn zone_distance(&self, p: Point) -> f64 {
        self.refine_near
            .iter()
            .map(|z| z.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// The target cell size (longest edge) at `p`, m.
    pub fn size_at(&self, p: Point) -> f64 {
        self.size_at_distance(self.zone_distance(p))
    }

    /// The target size for a triangle: h at a lower bound of its distance from the zones.
    pub(super) fn size_of_triangle(&self, corners: [Point; 3]) -> f64 {
        if self.refine_near.is_empty() || self.fine_cell_size.is_none() {
            return self.cell_size;
        }
        let c = [
            (corners[0][0] + corners[1][0] + corners[2][0]) / 3.0,
            (corners[0][1] + corners[1][1] + corners[2][1]) / 3.0,
        ];
        let reach = corners.iter().map(|&p| length(c, p)).fold(0.0, f64::max);
        self.size_at_distance((self.zone_distance(c) - reach).max(0.0))
    }

    pub(super) fn validate(&self) -> Result<(), PolygonMeshError> {
        let bad = |m: String| Err(PolygonMeshError::Options(m));
        if !(self.cell_size.is_finite() && self.cell_size > 0.0) {
            return bad(format!(
                "cell_size must be positive, got {}",
                self.cell_size
            ));
        }
        if !(self.min_angle_deg > 0.0 && self.min_angle_deg <= 34.0) {
            return bad(format!(
                "min_angle_deg must be in (0, 34] (refinement may not end above that), got {}",
                self.min_angle_deg
            ));
        }
        if let Some(fine) = self.fine_cell_size
            && !(fine.is_finite() && fine > 0.0 && fine <= self.cell_size)
        {
            return bad(format!(
                "fine_cell_size must be positive and at most cell_size {}, got {fine}",
                self.cell_size
            ));
        }
        if !self.refine_near.is_empty() && self.fine_cell_size.is_none() {
            return bad("refinement zones need a fine_cell_size".to_string());
        }
        if let Some(k) = self.refine_near.iter().position(|z| !z.is_valid()) {
            return bad(format!(
                "refinement zone {k} needs finite points and a non-negative width"
            ));
        }
        if !(self.grading.is_finite() && self.grading > 0.0) {
            return bad(format!("grading must be positive, got {}", self.grading));
        }
        Ok(())
    }
}

/// What meshing made. Cell sizes are longest triangle edges, m.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshReport {
    /// Number of nodes.
    pub nodes: usize,
    /// Number of triangles.
    pub triangles: usize,
    /// The shortest longest edge of any triangle, m.
    pub smallest_cell: f64,
    /// The longest edge of any triangle, m.
    pub largest_cell: f64,
    /// The smallest angle of any triangle, degrees.
    pub smallest_angle_deg: f64,
    /// How many refine-and-insert passes the grading took.
    pub passes: usize,
}

/// Why a polygon could not be meshed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolygonMeshError {
    #[error("mesh options: {0}")]
    Options(String),
    #[error("the mesh would need more than max_nodes = {max_nodes} nodes")]
    TooManyNodes { max_nodes: usize },
    #[error("the triangulation failed: {0}")]
    Triangulation(String),
    #[error("the size field was not met after {passes} passes")]
    NotConverged { passes: usize },
    #[error(transparent)]
    Mesh(#[from] MeshError),
}
