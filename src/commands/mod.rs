//! The subcommands of the `floecrack` binary, one file each.

pub mod bench;
pub mod ensemble;
pub mod gallery;
pub mod merge;
pub mod report;
pub mod run;
pub mod sweep;

/// Why a command failed; each class has its exit status.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (configuration, arguments, an output folder that cannot be written):
    /// exit status 2.
    Input(String),
    /// A numerical or I/O failure during the work: exit status 1.
    Run(String),
}
