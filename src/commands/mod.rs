//! The subcommands of the `floecrack` binary, one file each.
//!
//! Each parses its arguments, calls [`floecrack::study`], prints, and maps errors to the exit
//! status (docs/reference/exit-statuses.md).

pub mod bench;
pub mod config;
pub mod ensemble;
pub mod gallery;
pub mod merge;
pub mod report;
pub mod run;
pub mod split;
pub mod split_all;
pub mod sweep;

use floecrack::study::ensemble::EnsembleError;
use floecrack::study::gallery::GalleryError;
use floecrack::study::report::ReportError;
use floecrack::study::resources;

/// Why a command failed; each class has its exit status.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (configuration, arguments, an output folder that cannot be written):
    /// exit status 2.
    Input(String),
    /// A numerical or I/O failure during the work: exit status 1.
    Run(String),
}

/// `--jobs`, or by default one per core.
fn jobs_or_cores(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `--threads` of a single run, or by default [`resources::SINGLE_RUN_THREADS`].
fn threads_or_cores(threads: Option<usize>) -> Result<usize, Failure> {
    match threads {
        Some(0) => Err(Failure::Input(
            "--threads must be at least 1, got 0".to_string(),
        )),
        Some(n) => Ok(n),
        None => Ok(resources::SINGLE_RUN_THREADS),
    }
}

/// A library error that tells whether the user's input is at fault.
pub trait Classify: std::fmt::Display {
    /// Whether the error is the user's input (exit status 2) rather than a failure of the
    /// work (exit status 1).
    fn is_input(&self) -> bool;
}

impl Classify for EnsembleError {
    fn is_input(&self) -> bool {
        EnsembleError::is_input(self)
    }
}

impl Classify for GalleryError {
    fn is_input(&self) -> bool {
        GalleryError::is_input(self)
    }
}

impl Classify for ReportError {
    fn is_input(&self) -> bool {
        ReportError::is_input(self)
    }
}

/// `?` on a library error gives [`Failure::Input`] or [`Failure::Run`] as the error says.
impl<E: Classify> From<E> for Failure {
    fn from(error: E) -> Failure {
        if error.is_input() {
            Failure::Input(error.to_string())
        } else {
            Failure::Run(error.to_string())
        }
    }
}

/// Prints each distinct warning of a batch of floes once, with how many floes gave it.
pub fn print_warning_counts<'a>(warnings: impl IntoIterator<Item = &'a String>) {
    let mut counts: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
    for w in warnings {
        *counts.entry(w.as_str()).or_default() += 1;
    }
    for (text, count) in counts {
        if count == 1 {
            eprintln!("warning (1 floe): {text}");
        } else {
            eprintln!("warning ({count} floes): {text}");
        }
    }
}

/// `--force`: run meshes larger than the memory the machine has free.
static FORCE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Sets `--force` for the commands of this process.
pub fn set_force(force: bool) {
    FORCE.store(force, std::sync::atomic::Ordering::Relaxed);
}

/// Refuses (bad input, exit 2) a mesh of about `nodes` nodes, run `parallel` at a time,
/// whose memory estimate exceeds the memory available ([`resources::check_memory`]), unless
/// `--force` is given; the message gives the estimate, so that the user can choose a coarser
/// mesh or fewer jobs.
pub fn check_memory(nodes: Option<u64>, parallel: usize, what: &str) -> Result<(), Failure> {
    if FORCE.load(std::sync::atomic::Ordering::Relaxed) {
        return Ok(());
    }
    resources::check_memory(nodes, parallel)
        .map_err(|e| Failure::Input(format!("{what}: {e}, or pass --force to try anyway")))
}
