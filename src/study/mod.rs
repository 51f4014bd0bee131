//! The studies a user runs, built from the configuration: one floe ([`experiment`], the only
//! place a [`crate::io::config::Config`] becomes a [`crate::problem::Problem`], and
//! [`record`], which runs it and writes every output), the gallery of random floes
//! ([`gallery`]), ensembles and sweeps ([`ensemble`]), their report and statistics
//! ([`report`], [`stats`]), the benchmarks ([`mod@bench`]), a DEM's floe and contacts as a
//! split ([`split`]) and the memory admission check of every command ([`resources`]).
//!
//! Entry points: [`experiment::Floe`] and [`record::run_recorded`] for one floe,
//! [`ensemble::Ensemble`] for many.

pub mod bench;
pub mod ensemble;
pub mod experiment;
pub mod gallery;
pub mod record;
pub mod report;
pub mod resources;
pub mod split;
pub mod split_all;
pub mod stats;
