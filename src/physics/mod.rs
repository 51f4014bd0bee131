//! The ice as a material: what the floe is made of and how thick it is.
//!
//! [`material`] holds the elastic and fracture constants and the energy splits (docs/model.md,
//! Unknowns and energy; Tension–compression split); [`thickness`] the thickness field h(x)
//! with its random networks of thin ice (docs/model.md, Stochastic thickness); [`grid`] gridded
//! thickness as it comes from imagery. Entry points: [`material::Material`] and
//! [`thickness::Thickness`], both data that a [`crate::problem::Problem`] takes.

pub mod grid;
pub mod material;
pub mod thickness;
