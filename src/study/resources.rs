//! Resource checks before a run starts: the memory a mesh needs against the memory the
//! machine has free ([`check_memory`], the one admission check of the command line and the
//! Python bindings), so that a mesh too large is refused with a message instead of ending
//! in an allocation failure; and the threads of one floe ([`with_threads`]).

use crate::io::config::{Config, MeshKind};

/// A run refused because its mesh needs more memory than is available.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "a mesh of about {nodes} nodes needs about {:.1} GiB{}, more than the {:.1} GiB of memory available; choose a coarser mesh{}",
    gib(*.need),
    if *.parallel > 1 { format!(" ({} floes at a time)", .parallel) } else { String::new() },
    gib(*.available),
    if *.parallel > 1 { " or fewer jobs" } else { "" }
)]
pub struct MemoryError {
    /// About how many nodes the mesh has.
    pub nodes: u64,
    /// How many floes run at a time.
    pub parallel: usize,
    /// The estimate for all of them, bytes.
    pub need: u64,
    /// The memory available, bytes.
    pub available: u64,
}

fn gib(bytes: u64) -> f64 {
    bytes as f64 / (1u64 << 30) as f64
}

/// Refuses a mesh of about `nodes` nodes, run `parallel` at a time, whose memory estimate
/// ([`memory_estimate`]) exceeds the memory available ([`available_memory`]). Passes when
/// either is unknown.
pub fn check_memory(nodes: Option<u64>, parallel: usize) -> Result<(), MemoryError> {
    let (Some(nodes), Some(available)) = (nodes, available_memory()) else {
        return Ok(());
    };
    let parallel = parallel.max(1);
    let need = memory_estimate(nodes).saturating_mul(parallel as u64);
    if need <= available {
        return Ok(());
    }
    Err(MemoryError {
        nodes,
        parallel,
        need,
        available,
    })
}

/// The memory available to a new run, bytes (`MemAvailable` of `/proc/meminfo`; `None`
/// where it cannot be read). Compared with [`memory_estimate`] before a run starts.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// The memory a run on a mesh of `nodes` nodes needs, bytes: 20 MiB plus 350·log₂(n) bytes
/// per node, which bounds what was measured (maximum resident set of one traction step:
/// 58 MB at 100 × 100 cells, 175 MB at 200 × 200, 658 MB at 400 × 400; the Cholesky factor
/// of the elasticity system, which grows as n log n, is most of it) by 18 to 51 %; with the
/// single-precision copy of that factor that `loading.inner_tolerance = "adaptive"` keeps
/// (half the factor again: 65 MB at 100 × 100, 208 MB at 200 × 200 on a random floe's fast
/// ramp, 803 MB at 400 × 400), by 5 to 25 %.
pub fn memory_estimate(nodes: u64) -> u64 {
    let n = nodes.max(2) as f64;
    ((20u64 << 20) as f64 + 350.0 * n * n.log2()).min(u64::MAX as f64) as u64
}

/// About how many nodes the configuration's mesh has, before it is built: exact for the
/// structured mesh, from the floe's area and the cell sizes for a Delaunay mesh (a lower
/// bound: the refinement around a random network's lines and at loads is not counted),
/// `None` for a Gmsh file (its size is the file's).
pub fn estimated_nodes(config: &Config) -> Option<u64> {
    let m = &config.mesh;
    match m.kind {
        MeshKind::Structured => {
            let nodes = (m.nx as u128 + 1) * (m.ny as u128 + 1);
            Some(nodes.min(u64::MAX as u128) as u64)
        }
        MeshKind::Gmsh => None,
        MeshKind::Delaunay => {
            // An equilateral triangle of side c has area (√3/4)c², and a triangulation has
            // about twice as many triangles as nodes.
            let per_node = |c: f64| 2.0 * (3f64.sqrt() / 4.0) * c * c;
            let area = config.floe_polygon().ok()?.area();
            let t = &config.thickness;
            let band = t.mollifier_width + 3.0 * t.mollifier_spread.sqrt();
            let fine = config.fine_cell_size();
            let lines: f64 = t
                .segments
                .iter()
                .map(|s| (s.b[0] - s.a[0]).hypot(s.b[1] - s.a[1]) * 2.0 * band)
                .sum();
            let nodes = area / per_node(m.cell_size) + lines / per_node(fine);
            Some(if nodes.is_finite() {
                nodes.min(u64::MAX as f64) as u64
            } else {
                u64::MAX
            })
        }
    }
}

/// The threads of a single run's factorisations and solves unless it asks for others: one.
/// faer's parallel kernels were slower than one thread on the paper's meshes on 2 cores
/// (docs/performance.md, "Both cores for one floe"); `--threads` asks for more.
pub const SINGLE_RUN_THREADS: usize = 1;

/// Runs `work` inside a rayon pool of `threads` threads, where a floe whose solver was given
/// as many ([`crate::study::experiment::Floe::set_threads`]) runs its factorisations and
/// triangular solves; with one thread (an ensemble's floe) `work` runs here, on this thread.
pub fn with_threads<T: Send>(threads: usize, work: impl FnOnce() -> T + Send) -> Result<T, String> {
    if threads <= 1 {
        return Ok(work());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))?;
    Ok(pool.install(work))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_bounds_the_measured_peaks_and_the_error_says_what_to_do() {
        // Measured peaks (bytes of resident memory, one traction step; see memory_estimate).
        // The estimate is above every measured peak, with the single-precision factor copy
        // too, and not more than 60 % above the plain run's.
        for (side, peak, adaptive) in [
            (100u64, 58e6, 65e6),
            (200, 175e6, 208e6),
            (400, 658e6, 803e6),
        ] {
            let estimate = memory_estimate((side + 1) * (side + 1)) as f64;
            assert!(
                estimate > adaptive && estimate < 1.6 * peak,
                "{side}: {estimate}"
            );
        }
        let e = MemoryError {
            nodes: 1000,
            parallel: 2,
            need: 3 << 30,
            available: 1 << 30,
        };
        let text = e.to_string();
        assert!(text.contains("3.0 GiB (2 floes at a time)"), "{text}");
        assert!(text.contains("coarser mesh or fewer jobs"), "{text}");
    }
}
