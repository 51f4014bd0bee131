//! The staggered loop allocates nothing: every buffer, the sparsity patterns and the
//! symbolic factors are made before it (STYLE.md; the "no allocation in that loop").

use floecrack::io::config::{Config, ElasticitySolver, PhaseSolver, Split, SplitMode};
use floecrack::solver::StopCriteria;
use floecrack::study::experiment::Floe;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Counts allocations while `COUNTING` is set.
struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn staggered_iterations_do_not_allocate() {
    use FractureModel::{At1, At2};
    use floecrack::io::config::{FractureModel, Irreversibility};
    // The fast and the plain solvers, the bound-constrained (AT1 with the bound) and history
    // phase steps with a commit, and the tension–compression split: the full mode's Newton
    // solve and the hybrid reset use buffers made with the solver; multigrid refills its
    // levels and cycles in buffers made with the hierarchy.
    let (reuse, cg) = (ElasticitySolver::Reuse, PhaseSolver::Cg);
    for (elasticity, phase, model, irreversibility, split, mode) in [
        (
            reuse,
            cg,
            At2,
            Irreversibility::None,
            Split::None,
            SplitMode::Full,
        ),
        (
            ElasticitySolver::Direct,
            PhaseSolver::Direct,
            At2,
            Irreversibility::None,
            Split::None,
            SplitMode::Full,
        ),
        (
            reuse,
            cg,
            At1,
            Irreversibility::Bound,
            Split::None,
            SplitMode::Full,
        ),
        (
            reuse,
            cg,
            At2,
            Irreversibility::History,
            Split::None,
            SplitMode::Full,
        ),
        (
            reuse,
            cg,
            At2,
            Irreversibility::None,
            Split::Spectral,
            SplitMode::Full,
        ),
        (
            reuse,
            cg,
            At2,
            Irreversibility::None,
            Split::Spectral,
            SplitMode::Hybrid,
        ),
        (
            ElasticitySolver::Multigrid,
            cg,
            At2,
            Irreversibility::None,
            Split::None,
            SplitMode::Full,
        ),
        (
            ElasticitySolver::Multigrid,
            cg,
            At2,
            Irreversibility::None,
            Split::Spectral,
            SplitMode::Hybrid,
        ),
    ] {
        let mut c = Config::default();
        c.mesh.nx = 30;
        c.mesh.ny = 30;
        c.thickness.kind = floecrack::io::config::ThicknessKind::Dfn;
        c.solver.elasticity_solver = elasticity;
        c.solver.phase_solver = phase;
        c.material.model = model;
        c.solver.irreversibility = irreversibility;
        c.material.split = split;
        c.material.split_mode = mode;
        c.resolve();
        let mut floe = Floe::new(&c).unwrap();
        let solver = floe.solver_mut();
        // The paper's problem carries the unit traction: the factor is L in N/m.
        solver.set_load_factor(30e3);
        let criteria = StopCriteria::plain(0.0, 3);
        // The first factorisations build the ordering and the numeric buffers.
        solver.minimise(criteria, |_| false).unwrap();
        solver.set_load_factor(45e3);
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.store(true, Ordering::Relaxed);
        let outcome = solver.minimise(StopCriteria::plain(0.0, 20), |s| s.phase_range().0 < -10.0);
        solver.commit();
        COUNTING.store(false, Ordering::Relaxed);
        let outcome = outcome.unwrap();
        assert_eq!(outcome.iterations, 20);
        assert_eq!(
            ALLOCATIONS.load(Ordering::Relaxed),
            0,
            "{elasticity:?}/{phase:?}/{model:?}/{irreversibility:?}/{split:?}/{mode:?}: the staggered loop allocated"
        );
    }
}
