//! A nested dissection fill-reducing ordering from the matrix graph alone (George's
//! automatic nested dissection with level-structure separators): a part of the graph is cut
//! by one level of a breadth-first search from a pseudo-peripheral vertex, the two sides are
//! ordered first (recursively) and the separator last, so that eliminating one side never
//! fills into the other. On a k × k mesh the separators have O(k) vertices and the
//! factorisation costs O(k³) flops. On the paper's elasticity pattern AMD's factorisation time
//! already grows as k³ (400 × 400 to 1000 × 1000 cells), and this ordering factorises no
//! faster (`cargo run --release --example orderings`; docs/performance.md), so the solvers
//! keep AMD.

/// Parts of at most this many vertices are not cut further; they keep their order.
const LEAF: usize = 64;

/// The search for a pseudo-peripheral vertex restarts from the far end at most this often.
const PERIPHERAL_SEARCHES: usize = 3;

/// The elimination order of a symmetric pattern given by its lower triangle in compressed
/// columns (`col_ptr`, `row_idx`; the diagonal may be present): `order[k]` is the vertex
/// eliminated k-th. Vertices without neighbours come out in their own order.
pub fn nested_dissection(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Vec<usize> {
    let graph = Graph::from_lower(n, col_ptr, row_idx);
    let mut search = Search::new(n);
    let mut order = Vec::with_capacity(n);
    // Work to do, last first: cut a part, or put a separator into the order.
    enum Task {
        Cut(Vec<u32>),
        Emit(Vec<u32>),
    }
    let mut tasks = vec![Task::Cut((0..n as u32).collect())];
    while let Some(task) = tasks.pop() {
        let part = match task {
            Task::Emit(vertices) => {
                order.extend(vertices.iter().map(|&v| v as usize));
                continue;
            }
            Task::Cut(part) if part.len() <= LEAF => {
                order.extend(part.iter().map(|&v| v as usize));
                continue;
            }
            Task::Cut(part) => part,
        };
        match search.split(&graph, &part) {
            Split::Components(reached, rest) => {
                tasks.push(Task::Cut(rest));
                tasks.push(Task::Cut(reached));
            }
            Split::Separator(a, b, separator) => {
                tasks.push(Task::Emit(separator));
                tasks.push(Task::Cut(b));
                tasks.push(Task::Cut(a));
            }
            Split::Whole => order.extend(part.iter().map(|&v| v as usize)),
        }
    }
    order
}

/// The inverse of an elimination order: `inverse[v]` is the step at which vertex v is
/// eliminated (faer's permutations take both).
pub fn inverse_order(order: &[usize]) -> Vec<usize> {
    let mut inverse = vec![0; order.len()];
    for (k, &v) in order.iter().enumerate() {
        inverse[v] = k;
    }
    inverse
}

/// The symmetric adjacency without the diagonal.
struct Graph {
    start: Vec<usize>,
    neighbours: Vec<u32>,
}

impl Graph {
    fn from_lower(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Graph {
        let mut degree = vec![0usize; n];
        for c in 0..n {
            for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
                if r != c {
                    degree[r] += 1;
                    degree[c] += 1;
                }
            }
        }
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        for d in &degree {
            start.push(start.last().copied().unwrap_or(0) + d);
        }
        let mut fill = start[..n].to_vec();
        let mut neighbours = vec![0u32; start[n]];
        for c in 0..n {
            for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
                if r != c {
                    neighbours[fill[r]] = c as u32;
                    fill[r] += 1;
                    neighbours[fill[c]] = r as u32;
                    fill[c] += 1;
                }
            }
        }
        Graph { start, neighbours }
    }

    fn of(&self, v: u32) -> &[u32] {
        &self.neighbours[self.start[v as usize]..self.start[v as usize + 1]]
    }
}

/// How a part is cut.
enum Split {
    /// The part is not connected: the component reached from its first vertex, the rest.
    Components(Vec<u32>, Vec<u32>),
    /// Two sides and the separator between them.
    Separator(Vec<u32>, Vec<u32>, Vec<u32>),
    /// Too shallow to cut (a clique, for example).
    Whole,
}

/// Breadth-first searches restricted to one part, with stamps instead of cleared arrays.
struct Search {
    /// The part each vertex was last put in (a stamp per cut).
    part: Vec<u32>,
    /// The search each vertex was last reached by, and its level there.
    seen: Vec<u32>,
    level: Vec<u32>,
    stamp: u32,
    queue: Vec<u32>,
}

impl Search {
    fn new(n: usize) -> Search {
        Search {
            part: vec![0; n],
            seen: vec![0; n],
            level: vec![0; n],
            stamp: 0,
            queue: Vec::with_capacity(n),
        }
    }

    fn next_stamp(&mut self) -> u32 {
        self.stamp += 1;
        self.stamp
    }

    /// Levels from `root` inside the part stamped `part`; leaves the reached vertices in
    /// `queue` in order of level and returns the depth (the last level).
    fn levels(&mut self, graph: &Graph, part: u32, root: u32) -> u32 {
        let stamp = self.next_stamp();
        self.queue.clear();
        self.queue.push(root);
        self.seen[root as usize] = stamp;
        self.level[root as usize] = 0;
        let mut head = 0;
        while head < self.queue.len() {
            let v = self.queue[head];
            head += 1;
            let next = self.level[v as usize] + 1;
            for &w in graph.of(v) {
                let w_ = w as usize;
                if self.part[w_] == part && self.seen[w_] != stamp {
                    self.seen[w_] = stamp;
                    self.level[w_] = next;
                    self.queue.push(w);
                }
            }
        }
        self.queue.last().map_or(0, |&v| self.level[v as usize])
    }

    fn split(&mut self, graph: &Graph, vertices: &[u32]) -> Split {
        let part = self.next_stamp();
        for &v in vertices {
            self.part[v as usize] = part;
        }
        // A pseudo-peripheral root: restart from a vertex of least degree on the last
        // level while the depth grows.
        let mut root = vertices[0];
        let mut depth = self.levels(graph, part, root);
        if self.queue.len() < vertices.len() {
            let reached = self.queue.clone();
            let stamp = self.seen[root as usize];
            let rest = vertices
                .iter()
                .copied()
                .filter(|&v| self.seen[v as usize] != stamp)
                .collect();
            return Split::Components(reached, rest);
        }
        for _ in 0..PERIPHERAL_SEARCHES {
            let far = self
                .queue
                .iter()
                .rev()
                .take_while(|&&v| self.level[v as usize] == depth)
                .copied()
                .min_by_key(|&v| graph.of(v).len())
                .unwrap_or(root);
            let far_depth = self.levels(graph, part, far);
            if far_depth <= depth {
                self.levels(graph, part, root);
                break;
            }
            root = far;
            depth = far_depth;
        }
        if depth < 2 {
            return Split::Whole;
        }
        // The level to cut at: the smallest one that leaves between 35 % and 65 % of the
        // part below it, or else the one where the half is crossed.
        let mut sizes = vec![0usize; depth as usize + 1];
        for &v in &self.queue {
            sizes[self.level[v as usize] as usize] += 1;
        }
        let total = vertices.len();
        let mut below = 0;
        let mut best: Option<(usize, usize)> = None;
        let mut half = None;
        for (m, &size) in sizes.iter().enumerate().take(depth as usize).skip(1) {
            below += sizes[m - 1];
            if half.is_none() && 2 * (below + size) >= total {
                half = Some(m);
            }
            if 20 * below >= 7 * total
                && 20 * (below + size) <= 13 * total
                && best.is_none_or(|(_, s)| size < s)
            {
                best = Some((m, size));
            }
        }
        let Some(cut) = best.map(|(m, _)| m).or(half) else {
            return Split::Whole;
        };
        let cut = cut as u32;
        // The separator is the cut level's vertices that touch the level above it; the
        // others join the lower side.
        let (mut a, mut b, mut separator) = (Vec::new(), Vec::new(), Vec::new());
        for &v in &self.queue {
            let l = self.level[v as usize];
            if l < cut {
                a.push(v);
            } else if l > cut {
                b.push(v);
            } else if graph
                .of(v)
                .iter()
                .any(|&w| self.part[w as usize] == part && self.level[w as usize] == cut + 1)
            {
                separator.push(v);
            } else {
                a.push(v);
            }
        }
        Split::Separator(a, b, separator)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lower pattern of the 5-point Laplacian on a k × k grid of vertices.
    fn grid(k: usize) -> (usize, Vec<usize>, Vec<usize>) {
        let n = k * k;
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for j in 0..k {
            for i in 0..k {
                let v = j * k + i;
                row_idx.push(v);
                if i + 1 < k {
                    row_idx.push(v + 1);
                }
                if j + 1 < k {
                    row_idx.push(v + k);
                }
                col_ptr.push(row_idx.len());
            }
        }
        (n, col_ptr, row_idx)
    }

    #[test]
    fn the_order_is_a_permutation() {
        for k in [1, 2, 7, 30] {
            let (n, c, r) = grid(k);
            let mut order = nested_dissection(n, &c, &r);
            order.sort_unstable();
            assert_eq!(order, (0..n).collect::<Vec<_>>(), "k = {k}");
        }
        // Two components and an isolated vertex.
        let order = nested_dissection(5, &[0, 2, 3, 4, 5, 6], &[0, 1, 1, 2, 3, 4]);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn a_grid_fills_less_than_in_its_natural_order_and_about_as_little_as_with_amd() {
        // The natural order of a k × k grid fills its band: about k entries per column;
        // nested dissection's fill grows as n log n.
        use faer::Side;
        use faer::sparse::SymbolicSparseColMatRef;
        use faer::sparse::linalg::cholesky::{
            CholeskySymbolicParams, SymmetricOrdering, factorize_symbolic_cholesky,
        };
        let k = 60;
        let (n, c, r) = grid(k);
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &c, None, &r);
        fn entries(
            pattern: SymbolicSparseColMatRef<'_, usize>,
            ordering: SymmetricOrdering<'_, usize>,
        ) -> usize {
            factorize_symbolic_cholesky(
                pattern,
                Side::Lower,
                ordering,
                CholeskySymbolicParams::default(),
            )
            .expect("symbolic")
            .len_val()
        }
        let in_order = |order: &[usize]| {
            let inverse = inverse_order(order);
            entries(
                pattern,
                SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(order, &inverse, n)),
            )
        };
        let nd = in_order(&nested_dissection(n, &c, &r));
        let natural = in_order(&(0..n).collect::<Vec<_>>());
        let amd = entries(pattern, SymmetricOrdering::Amd);
        assert!(
            2 * nd < natural,
            "nested dissection {nd}, natural {natural}"
        );
        assert!(2 * nd < 3 * amd, "nested dissection {nd}, AMD {amd}");
    }
}
