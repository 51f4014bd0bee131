//! What a run reports (`summary.json`): the load steps, the outcome, the mesh, the thickness
//! and the fragments of the final state. Built by [`crate::protocols::run`]; every writer
//! (summary, pictures, tables) takes a [`RunReport`], never the configuration.

use crate::fem::Elements;
use crate::mesh::{Mesh, MeshQuality};
use crate::physics::thickness::{Segment, ThicknessField};
use crate::post::fragments::Fragments;
use crate::protocols::StepRecord;
use crate::solver::Timings;
use serde::Serialize;

/// The mesh of a run, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshInfo {
    pub nodes: usize,
    pub triangles: usize,
    /// m (the largest side of a triangle's bounding box: the structured mesh's squares).
    pub cell_size: f64,
    /// The shortest and longest triangle edges (m) and the smallest angle (degrees).
    #[serde(flatten)]
    pub quality: MeshQuality,
    /// Triangles given clockwise and turned (a Gmsh file's).
    pub reoriented: usize,
}

/// The thickness field of a run, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThicknessInfo {
    /// ∫h / |Ω|, m.
    pub mean: f64,
    /// Smallest nodal thickness, m.
    pub min: f64,
    pub floor_active: bool,
    /// α of eq. 14.
    pub alpha: f64,
    pub segments: Vec<SegmentInfo>,
}

/// One thin-ice segment, as reported (angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentInfo {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub angle: f64,
    pub length: f64,
    pub height: f64,
}

impl From<&Segment> for SegmentInfo {
    fn from(s: &Segment) -> Self {
        SegmentInfo {
            a: s.a,
            b: s.b,
            angle: s.angle_deg(),
            length: s.length(),
            height: s.height,
        }
    }
}

/// The result of one floe run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    pub fractured: bool,
    /// The first traction at which the floe broke, N/m (the paper's traction ramp only).
    pub critical_load: Option<f64>,
    /// With `[[loads]]`: the first load factor at which the floe broke.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_load_factor: Option<f64>,
    /// The intact floe's reaction at the prescribed displacement, N (displacement loading).
    pub intact_reaction: Option<f64>,
    pub steps: Vec<StepRecord>,
    /// The settled crack's displacement steps (their `load` is the multiplier of the last
    /// held state's displacement of the loaded dofs); empty when not settled.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub settle: Vec<StepRecord>,
    pub warnings: Vec<String>,
    pub seconds: f64,
    pub mesh: MeshInfo,
    pub thickness: ThicknessInfo,
    /// Where the time went: the parts of the half-steps and counts of the linear solves.
    pub timings: Timings,
    /// The pieces of the final state (`fragments.geojson` has their outlines).
    pub fragments: FragmentSummary,
}

/// The fragments of a run's final state, as `summary.json` reports them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FragmentSummary {
    pub count: usize,
    /// m², by fragment.
    pub areas: Vec<f64>,
    pub cracks: Vec<CrackSummary>,
}

/// One crack (an interface between two fragments), as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrackSummary {
    /// m.
    pub length: f64,
    /// Whether it runs from boundary to boundary.
    pub spans: bool,
}

impl FragmentSummary {
    /// The summary of `fragments`.
    pub fn of(fragments: &Fragments) -> FragmentSummary {
        FragmentSummary {
            count: fragments.pieces.len(),
            areas: fragments.pieces.iter().map(|p| p.area).collect(),
            cracks: fragments
                .cracks
                .iter()
                .map(|c| CrackSummary {
                    length: c.length,
                    spans: c.spans,
                })
                .collect(),
        }
    }
}

impl MeshInfo {
    /// The size figures of `mesh`.
    pub fn of(mesh: &Mesh) -> MeshInfo {
        MeshInfo {
            nodes: mesh.node_count(),
            triangles: mesh.triangles().len(),
            cell_size: mesh.cell_size(),
            quality: mesh.quality(),
            reoriented: mesh.reoriented(),
        }
    }
}

/// The thickness figures of a run with these elements and field.
pub fn thickness_info(el: &Elements, field: &ThicknessField) -> ThicknessInfo {
    let area: f64 = el.area.iter().sum();
    ThicknessInfo {
        mean: el.thickness_integral.iter().sum::<f64>() / area,
        min: el
            .nodal_thickness
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
        floor_active: el.floor_active,
        alpha: field.alpha(),
        segments: field.segments.iter().map(SegmentInfo::from).collect(),
    }
}
