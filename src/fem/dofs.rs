//! Degrees of freedom: which are unknowns of a linear system and which are fixed (Dirichlet
//! values), where each element's local pairs land in the system's values, and the lifting of
//! fixed values to the right-hand side. Both fields (u with two dofs per node, s with one) use
//! this one map, so the scatter "does not depend on the equation" (deal.II step-8).

use crate::linalg::{LinalgError, Pattern, SpdSystem};
use std::any::Any;
use std::sync::{Arc, Mutex, PoisonError};

/// Where a dof lives in a system: an unknown's index, or nothing (a fixed value). A packed
/// `u32` keeps the per-element position tables small; [`Slot::get`] is the only way to read it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot(u32);

impl Slot {
    const NONE: Slot = Slot(u32::MAX);

    fn of(index: usize) -> Slot {
        debug_assert!(index < u32::MAX as usize);
        Slot(index as u32)
    }

    /// The unknown's index, or `None` for a fixed dof or an absent pair.
    #[inline]
    pub fn get(self) -> Option<usize> {
        (self != Slot::NONE).then_some(self.0 as usize)
    }
}

/// Position of the local pair (p, q), p ≥ q, in a packed lower triangle.
pub const fn lower(p: usize, q: usize) -> usize {
    p * (p + 1) / 2 + q
}

/// The numbering of the free dofs of one field, in increasing dof order.
#[derive(Debug, Clone)]
pub struct DofMap {
    slots: Vec<Slot>,
    free: Vec<usize>,
}

impl DofMap {
    /// `count` dofs of which those in `fixed` are held (a dof may appear several times).
    pub fn new(count: usize, fixed: impl IntoIterator<Item = usize>) -> DofMap {
        let mut is_fixed = vec![false; count];
        for f in fixed {
            is_fixed[f] = true;
        }
        let mut slots = Vec::with_capacity(count);
        let mut free = Vec::with_capacity(count);
        for (dof, fixed) in is_fixed.into_iter().enumerate() {
            if fixed {
                slots.push(Slot::NONE);
            } else {
                slots.push(Slot::of(free.len()));
                free.push(dof);
            }
        }
        DofMap { slots, free }
    }

    /// The unknown of `dof`, or `None` when it is fixed.
    #[inline]
    pub fn unknown(&self, dof: usize) -> Option<usize> {
        self.slots[dof].get()
    }

    /// Whether `dof` is fixed.
    pub fn is_fixed(&self, dof: usize) -> bool {
        self.slots[dof].get().is_none()
    }

    /// The dof of each unknown.
    pub fn free_dofs(&self) -> &[usize] {
        &self.free
    }

    /// Number of unknowns.
    pub fn unknowns(&self) -> usize {
        self.free.len()
    }

    /// Copies the free entries of the full vector `full` into `unknowns`.
    pub fn gather(&self, full: &[f64], unknowns: &mut [f64]) {
        for (k, &d) in self.free.iter().enumerate() {
            unknowns[k] = full[d];
        }
    }

    /// Writes `unknowns` into the free entries of the full vector `full`.
    pub fn scatter(&self, unknowns: &[f64], full: &mut [f64]) {
        for (k, &d) in self.free.iter().enumerate() {
            full[d] = unknowns[k];
        }
    }
}

/// Per element of one field with `K` local dofs (`P` = K(K+1)/2 pairs): where each local pair
/// (p ≥ q) lands in the system's values, and a bit per local dof that is fixed.
#[derive(Debug, Clone)]
pub struct ElementScatter<const K: usize, const P: usize> {
    local: Vec<[usize; K]>,
    positions: Vec<[Slot; P]>,
    fixed_mask: Vec<u8>,
}

impl<const K: usize, const P: usize> ElementScatter<K, P> {
    /// Builds the system of `name` with the pattern of the elements' local dofs `local`
    /// (global dof numbers) and the table of value positions.
    pub fn new(
        name: &'static str,
        dofs: &DofMap,
        local: Vec<[usize; K]>,
    ) -> Result<(SpdSystem, ElementScatter<K, P>), LinalgError> {
        const { assert!(P == K * (K + 1) / 2 && K <= 8) };
        let unknowns: Vec<[Option<usize>; K]> =
            local.iter().map(|l| l.map(|d| dofs.unknown(d))).collect();
        let system =
            SpdSystem::from_elements(name, dofs.unknowns(), unknowns.iter().map(|u| &u[..]))?;
        let mut positions = Vec::with_capacity(local.len());
        let mut fixed_mask = Vec::with_capacity(local.len());
        for u in &unknowns {
            let mut e = [Slot::NONE; P];
            let mut mask = 0u8;
            for p in 0..K {
                let Some(up) = u[p] else {
                    mask |= 1 << p;
                    continue;
                };
                for q in 0..=p {
                    if let Some(uq) = u[q] {
                        e[lower(p, q)] = system.position(up, uq).map_or(Slot::NONE, Slot::of);
                    }
                }
            }
            positions.push(e);
            fixed_mask.push(mask);
        }
        Ok((
            system,
            ElementScatter {
                local,
                positions,
                fixed_mask,
            },
        ))
    }

    /// As [`ElementScatter::new`], but when `cache` holds a system of the same name, the same
    /// held dofs and the same element dofs (an earlier floe on this mesh), its pattern,
    /// symbolic factor and position table are reused instead of being built again.
    pub fn new_shared(
        name: &'static str,
        dofs: &DofMap,
        local: Vec<[usize; K]>,
        cache: &SystemCache,
    ) -> Result<(SpdSystem, ElementScatter<K, P>), LinalgError> {
        if let Some(found) = cache.find::<K, P>(name, dofs, &local) {
            return Ok(found);
        }
        let (system, scatter) = ElementScatter::new(name, dofs, local)?;
        cache.insert(CachedSystem {
            name,
            count: dofs.slots.len(),
            free: dofs.free.clone(),
            scatter: scatter.clone(),
            pattern: Arc::clone(system.pattern()),
        });
        Ok((system, scatter))
    }

    /// The global dofs of element `t`.
    #[inline]
    pub fn local_dofs(&self, t: usize) -> &[usize; K] {
        &self.local[t]
    }

    /// Adds the lower triangle of the element matrix `m` of element `t` to `values`, without
    /// lifting (for a correction that vanishes on the fixed dofs).
    #[inline]
    pub fn add_matrix(&self, t: usize, m: &[[f64; K]; K], values: &mut [f64]) {
        let pos = &self.positions[t];
        for p in 0..K {
            for q in 0..=p {
                if let Some(ix) = pos[lower(p, q)].get() {
                    values[ix] += m[p][q];
                }
            }
        }
    }

    /// Adds the element matrix `m` of element `t` (full and symmetric in value; the lower
    /// triangle goes into `values`) and lifts the fixed values `x` (the full vector of the
    /// field) to `rhs`: rhs_p −= m_pq x_q for every free p and fixed q.
    #[inline]
    pub fn add(
        &self,
        t: usize,
        m: &[[f64; K]; K],
        dofs: &DofMap,
        x: &[f64],
        values: &mut [f64],
        rhs: &mut [f64],
    ) {
        let pos = &self.positions[t];
        for p in 0..K {
            for q in 0..=p {
                if let Some(ix) = pos[lower(p, q)].get() {
                    values[ix] += m[p][q];
                }
            }
        }
        let mask = self.fixed_mask[t];
        if mask != 0 {
            let local = &self.local[t];
            for p in 0..K {
                if mask & (1 << p) != 0 {
                    continue;
                }
                let Some(row) = dofs.unknown(local[p]) else {
                    continue;
                };
                for q in 0..K {
                    if mask & (1 << q) != 0 {
                        rhs[row] -= m[p][q] * x[local[q]];
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbering_skips_fixed_dofs_in_order() {
        let map = DofMap::new(5, [3, 1, 3]);
        assert_eq!(map.free_dofs(), &[0, 2, 4]);
        assert_eq!(map.unknown(2), Some(1));
        assert_eq!(map.unknown(3), None);
        let mut u = [0.0; 3];
        map.gather(&[10.0, 11.0, 12.0, 13.0, 14.0], &mut u);
        assert_eq!(u, [10.0, 12.0, 14.0]);
        let mut full = [0.0; 5];
        map.scatter(&u, &mut full);
        assert_eq!(full, [10.0, 0.0, 12.0, 0.0, 14.0]);
    }

    #[test]
    fn lifting_moves_fixed_values_to_the_right_hand_side() {
        // One 2-dof "element" with dof 1 fixed at x1 = 3: the system is m00 u0 = −m01 x1.
        let map = DofMap::new(2, [1]);
        let (mut system, scatter) =
            ElementScatter::<2, 3>::new("test", &map, vec![[0, 1]]).expect("pattern");
        let m = [[2.0, -1.0], [-1.0, 2.0]];
        let mut rhs = [0.0];
        scatter.add(0, &m, &map, &[0.0, 3.0], system.values_mut(), &mut rhs);
        assert_eq!(rhs, [3.0]);
        system.factorize().expect("SPD");
        system.solve_in_place(&mut rhs);
        assert!((rhs[0] - 1.5).abs() < 1e-15);
    }
}

/// The most systems a [`SystemCache`] keeps (an ensemble needs two: elasticity and phase).
const CACHED_SYSTEMS: usize = 8;

/// The parts of linear systems that depend only on the mesh and the held dofs (patterns,
/// symbolic factors, position tables), kept for the next run on the same mesh: an ensemble
/// builds them once for all its floes, and its threads share them read-only. Cloning the
/// cache shares it.
#[derive(Clone, Default)]
pub struct SystemCache(Arc<Mutex<CacheState>>);

#[derive(Default)]
struct CacheState {
    systems: Vec<Arc<dyn Any + Send + Sync>>,
    /// What was built from a cached pattern (a multigrid hierarchy), with that pattern.
    derived: Vec<(Arc<Pattern>, Arc<dyn Any + Send + Sync>)>,
    hits: usize,
    derived_hits: usize,
}

struct CachedSystem<const K: usize, const P: usize> {
    name: &'static str,
    count: usize,
    free: Vec<usize>,
    scatter: ElementScatter<K, P>,
    pattern: Arc<Pattern>,
}

impl SystemCache {
    /// How many systems were taken from the cache instead of being built.
    pub fn hits(&self) -> usize {
        self.lock().hits
    }

    /// How many things derived from a pattern were taken from the cache
    /// ([`SystemCache::derived`]).
    pub fn derived_hits(&self) -> usize {
        self.lock().derived_hits
    }

    /// The `T` kept for `pattern` that `fits`, or else `make`'s, kept for the next caller (a
    /// multigrid hierarchy depends on the mesh and held dofs alone, as the pattern does).
    /// `make` runs without the lock held: two threads that miss at once both build one, and
    /// the first kept serves later callers.
    pub fn derived<T: Any + Send + Sync, E>(
        &self,
        pattern: &Arc<Pattern>,
        fits: impl Fn(&T) -> bool,
        make: impl FnOnce() -> Result<T, E>,
    ) -> Result<Arc<T>, E> {
        let find = |state: &CacheState| {
            state.derived.iter().find_map(|(p, d)| {
                let d = Arc::clone(d).downcast::<T>().ok()?;
                (Arc::ptr_eq(p, pattern) && fits(&d)).then_some(d)
            })
        };
        {
            let mut state = self.lock();
            if let Some(d) = find(&state) {
                state.derived_hits += 1;
                return Ok(d);
            }
        }
        let made = Arc::new(make()?);
        let mut state = self.lock();
        if let Some(d) = find(&state) {
            return Ok(d);
        }
        if state.derived.len() == CACHED_SYSTEMS {
            state.derived.remove(0);
        }
        state.derived.push((
            Arc::clone(pattern),
            Arc::clone(&made) as Arc<dyn Any + Send + Sync>,
        ));
        Ok(made)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, CacheState> {
        // The state is a list and a counter, consistent after any panic.
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn find<const K: usize, const P: usize>(
        &self,
        name: &str,
        dofs: &DofMap,
        local: &[[usize; K]],
    ) -> Option<(SpdSystem, ElementScatter<K, P>)> {
        let mut state = self.lock();
        let found = state.systems.iter().find_map(|entry| {
            let c = entry.downcast_ref::<CachedSystem<K, P>>()?;
            (c.name == name
                && c.count == dofs.slots.len()
                && c.free == dofs.free
                && c.scatter.local == local)
                .then(|| (SpdSystem::sharing_pattern(&c.pattern), c.scatter.clone()))
        });
        if found.is_some() {
            state.hits += 1;
        }
        found
    }

    fn insert<const K: usize, const P: usize>(&self, system: CachedSystem<K, P>) {
        let mut state = self.lock();
        if state.systems.len() == CACHED_SYSTEMS {
            state.systems.remove(0);
        }
        state.systems.push(Arc::new(system));
    }
}
