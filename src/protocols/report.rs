//! What a run reports (`summary.json`): the load steps, the outcome, the mesh, the thickness
//! and the fragments of the final state. Built by [`crate::protocols::run`]; every writer
//! (summary, pictures, tables) takes a [`RunReport`], never the configuration.

use crate::fem::Elements;
use crate::mesh::{Mesh, MeshQuality};
use crate::physics::thickness::{Segment, ThicknessField};
use crate::post::contacts::{DamageZone, FloeStress};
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
    /// Where the critical load lies: the highest load known to hold and the lowest known to
    /// break (the critical load); `None` when the floe never broke.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bracket: Option<CriticalBracket>,
    /// What a discrete-element model acts on, for a free floe under forces.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outcome: Option<FloeOutcome>,
}

/// The critical load between the highest load that held and the lowest that broke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriticalBracket {
    /// `None` when the first load tried broke the floe (below it, the intact state).
    pub held: Option<f64>,
    pub broken: f64,
}

/// What happened to a free floe under its forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The fracture test never fired up to the largest load factor asked for, and no damaged
    /// zone is as large as the smallest piece the fragments resolve.
    Holds,
    /// The final state is at least two pieces.
    Splits,
    /// The final (settled) state is one piece, but the fracture test fired or a zone of
    /// broken triangles is at least the smallest piece the fragments resolve: damage (at the
    /// contacts, as a rule) that separates nothing.
    Crushed,
}

impl Verdict {
    /// The word `summary.json` uses.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Splits => "splits",
            Verdict::Crushed => "crushed",
        }
    }
}

/// A free floe's outcome for a discrete-element model (docs/model.md, The split's model).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FloeOutcome {
    pub verdict: Verdict,
    /// The energy split of the model (`material.split`: `none` is the paper's model).
    pub split: String,
    /// `material.split_mode` (absent without a split).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub split_mode: Option<String>,
    /// The largest load factor asked for (`loading.max`).
    pub load_factor_asked: f64,
    /// The critical load factor (the lowest that broke), with its bracket in the report.
    pub critical_load_factor: Option<f64>,
    pub pieces: usize,
    /// The area of broken triangles (smallest nodal s below `fracture.phase_threshold`), m².
    pub damaged_area: f64,
    /// `damaged_area` over the floe's area.
    pub damaged_fraction: f64,
    /// The damaged zones, largest first (at most [`MAX_DAMAGE_ZONES`]), each with the load
    /// nearest to it.
    pub damage: Vec<DamageZone>,
    /// The floe-average stress of the forces at load factor 1, Pa.
    pub stress: FloeStress,
    /// The longest crack of the final state, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crack: Option<CrackDirection>,
}

/// The most damage zones a [`FloeOutcome`] lists.
pub const MAX_DAMAGE_ZONES: usize = 20;

/// A crack's direction against the floe-average stress.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CrackDirection {
    /// m.
    pub length: f64,
    /// Degrees in [0, 180) from the x axis.
    pub orientation_deg: f64,
    /// The angle to σ1's axis, degrees in [0, 90] ([`FloeStress::angle_to_major_deg`]).
    pub angle_to_major_deg: f64,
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
