//! The structured rectangle mesh as a grid ([`StructuredGrid`]): recognising it, and the
//! coarse grid nested in it with half the squares each way.

use crate::mesh::{Diagonal, Mesh};

/// The counts and the diagonal of a mesh made by [`Mesh::rectangle`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StructuredGrid {
    pub nx: usize,
    pub ny: usize,
    pub diagonal: Diagonal,
}

impl StructuredGrid {
    /// The grid of `mesh` when it is a structured rectangle: node (i, j) at index
    /// j·(n_x+1) + i on a uniform grid, and the triangles [`Mesh::rectangle`] makes with
    /// one of the diagonals, in its order; `None` for any other mesh.
    pub fn of(mesh: &Mesh) -> Option<StructuredGrid> {
        let nodes = mesh.nodes();
        let y0 = nodes.first()?[1];
        let nx = nodes
            .iter()
            .take_while(|x| x[1] == y0)
            .count()
            .checked_sub(1)?;
        if nx == 0 || !nodes.len().is_multiple_of(nx + 1) {
            return None;
        }
        let ny = nodes.len() / (nx + 1) - 1;
        if ny == 0 {
            return None;
        }
        let (x0, x1) = (nodes[0][0], nodes[nx][0]);
        let y1 = nodes[ny * (nx + 1)][1];
        // Coordinates to round-off of the rectangle's size.
        let tolerance = 1e-9 * (x1 - x0).abs().max((y1 - y0).abs());
        for j in 0..=ny {
            for i in 0..=nx {
                let x = nodes[j * (nx + 1) + i];
                let expected = [
                    x0 + (x1 - x0) * i as f64 / nx as f64,
                    y0 + (y1 - y0) * j as f64 / ny as f64,
                ];
                if (x[0] - expected[0]).abs() > tolerance || (x[1] - expected[1]).abs() > tolerance
                {
                    return None;
                }
            }
        }
        [Diagonal::Right, Diagonal::Left]
            .into_iter()
            .map(|diagonal| StructuredGrid { nx, ny, diagonal })
            .find(|grid| grid.triangles().eq(mesh.triangles().iter().copied()))
    }

    /// Whether the grid has a coarser one nested in it (both counts even).
    pub fn coarsens(&self) -> bool {
        self.nx.is_multiple_of(2) && self.ny.is_multiple_of(2)
    }

    /// The nested grid with half the squares each way.
    pub(super) fn coarse(&self) -> StructuredGrid {
        StructuredGrid {
            nx: self.nx / 2,
            ny: self.ny / 2,
            diagonal: self.diagonal,
        }
    }

    pub(super) fn node(&self, i: usize, j: usize) -> usize {
        j * (self.nx + 1) + i
    }

    pub(super) fn node_count(&self) -> usize {
        (self.nx + 1) * (self.ny + 1)
    }

    /// The triangles of [`Mesh::rectangle`] for this grid, in its order.
    pub(super) fn triangles(&self) -> impl Iterator<Item = [usize; 3]> + '_ {
        (0..self.ny).flat_map(move |j| {
            (0..self.nx).flat_map(move |i| {
                let (a, b, c, d) = (
                    self.node(i, j),
                    self.node(i + 1, j),
                    self.node(i + 1, j + 1),
                    self.node(i, j + 1),
                );
                match self.diagonal {
                    Diagonal::Right => [[a, b, c], [a, c, d]],
                    Diagonal::Left => [[a, b, d], [b, c, d]],
                }
            })
        })
    }

    /// The coarse nodes whose P1 interpolation gives the value at fine node `n` (this grid
    /// fine, [`StructuredGrid::coarse`] coarse), each with its weight.
    pub(super) fn parents(&self, n: usize) -> ([usize; 2], [f64; 2]) {
        let coarse = self.coarse();
        let (i, j) = (n % (self.nx + 1), n / (self.nx + 1));
        let (ci, cj) = (i / 2, j / 2);
        match (i % 2, j % 2) {
            (0, 0) => ([coarse.node(ci, cj), usize::MAX], [1.0, 0.0]),
            (1, 0) => ([coarse.node(ci, cj), coarse.node(ci + 1, cj)], [0.5, 0.5]),
            (0, _) => ([coarse.node(ci, cj), coarse.node(ci, cj + 1)], [0.5, 0.5]),
            // The centre of a coarse square: the midpoint of its diagonal.
            _ => match self.diagonal {
                Diagonal::Right => (
                    [coarse.node(ci, cj), coarse.node(ci + 1, cj + 1)],
                    [0.5, 0.5],
                ),
                Diagonal::Left => (
                    [coarse.node(ci, cj + 1), coarse.node(ci + 1, cj)],
                    [0.5, 0.5],
                ),
            },
        }
    }
}
