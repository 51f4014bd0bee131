//! What crosses the program's boundary: the configuration file and its `--set` overrides
//! ([`config`], read and validated once, at the door), input files read with a size limit
//! ([`input`]), and the writers of results ([`output`]: `summary.json`, `config.toml` and
//! `fields.vtu`; [`fields`]: the per-step VTU series; [`vtu`]: the VTK XML format itself).
//!
//! Entry point: [`config::Config::load`]. Nothing below [`crate::study`] uses this level.

pub mod config;
pub mod fields;
pub mod input;
pub mod output;
pub mod vtu;
