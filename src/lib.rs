//! floecrack: phase-field brittle fracture of sea-ice floes (Dinh, Giannakis, Slawinska,
//! Stadler, "Phase-field Models of Floe Fracture in Sea Ice").
//!
//! The data flow is one way: [`config`] → [`mesh`] → [`thickness`] → [`material`] →
//! [`loading`] → [`solver`] → [`experiment`] → [`output`]. The model and every convention
//! are those of `MODEL.md`.

pub mod acceleration;
pub mod bench;
pub mod config;
pub mod ensemble;
pub mod experiment;
pub mod fem;
pub mod fields;
pub mod figures;
pub mod gallery;
pub mod linalg;
pub mod loading;
pub mod material;
pub mod mesh;
pub mod output;
pub mod plot;
pub mod record;
pub mod report;
pub mod solver;
pub mod stats;
pub mod thickness;
pub mod vtu;
