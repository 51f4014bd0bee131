//! What was read into a [`Mesh`]: the triangles' nodes renumbered in the order of `$Nodes`
//! (the others dropped, the plane checked), the 1D physical groups as patches, and the
//! mesh's own checks reported with the Gmsh tags of the nodes and elements they name.

use super::sections::File;
use super::{GmshError, Problem};
use crate::mesh::{Mesh, MeshError, Patch};
use std::collections::BTreeMap;

/// A format error of the file `name`.
fn format_error(name: &str, section: &str, item: String, problem: Problem) -> GmshError {
    GmshError::Format {
        file: name.to_string(),
        section: section.to_string(),
        item,
        problem,
    }
}

impl File {
    /// The mesh of the triangles, their nodes and the 1D physical groups.
    pub(super) fn into_mesh(self, name: &str) -> Result<Mesh, GmshError> {
        let (kept, new_index) = self.kept_nodes(name)?;
        self.check_plane(&kept, name)?;
        let nodes: Vec<[f64; 2]> = kept
            .iter()
            .map(|&at| [self.nodes[at].1[0], self.nodes[at].1[1]])
            .collect();
        let index_of = |node: u64| new_index[self.node_index[&node]];
        let triangles: Vec<[usize; 3]> = self
            .triangles
            .iter()
            .map(|(_, t)| t.map(index_of))
            .collect();
        let patches = self.patches(&new_index, name)?;
        Mesh::new(nodes, triangles, patches).map_err(|error| self.mesh_error(&kept, error, name))
    }

    /// The nodes the triangles use, by their position in `nodes`, in the order of `$Nodes`,
    /// and per position its new index (`usize::MAX` for a dropped node).
    fn kept_nodes(&self, name: &str) -> Result<(Vec<usize>, Vec<usize>), GmshError> {
        let format =
            |section: &str, item: String, problem| format_error(name, section, item, problem);
        // The nodes the triangles use, by their position in `nodes`.
        let mut used = vec![false; self.nodes.len()];
        for &(tag, nodes) in &self.triangles {
            for node in nodes {
                let &at = self.node_index.get(&node).ok_or_else(|| {
                    format(
                        "$Elements",
                        format!("element {tag}"),
                        Problem::UnknownNode(node),
                    )
                })?;
                used[at] = true;
            }
        }
        // Their new indices, in the order of `$Nodes`; `usize::MAX` for a dropped node.
        let mut kept = Vec::new();
        let mut new_index = vec![usize::MAX; self.nodes.len()];
        for (at, _) in used.iter().enumerate().filter(|(_, u)| **u) {
            new_index[at] = kept.len();
            kept.push(at);
        }
        Ok((kept, new_index))
    }

    /// Refuses kept nodes off the plane of the first one, naming the node.
    fn check_plane(&self, kept: &[usize], name: &str) -> Result<(), GmshError> {
        // A plane mesh to round-off: Gmsh writes coordinates with 16 significant digits, so
        // nodes computed on a plane z = c differ from c by a few 1e-16 of the floe's size.
        let extent = |axis: usize| {
            let values = kept.iter().map(|&at| self.nodes[at].1[axis]);
            values.clone().fold(f64::NEG_INFINITY, f64::max) - values.fold(f64::INFINITY, f64::min)
        };
        if let Some(&first_at) = kept.first() {
            let first = self.nodes[first_at].1[2];
            let tolerance = 1e-9 * extent(0).max(extent(1)).max(first.abs());
            for &at in kept {
                let (tag, [_, _, z]) = self.nodes[at];
                // False for a NaN z (or first z) too: those are refused here.
                let in_plane = (z - first).abs() <= tolerance;
                if !in_plane {
                    return Err(format_error(
                        name,
                        "$Nodes",
                        format!("node {tag}"),
                        Problem::NotPlane { z, first },
                    ));
                }
            }
        }
        Ok(())
    }

    /// One patch per 1D physical group, in the order of their tags, made of the lines of its
    /// curves in the order of `$Elements` (nodes by their `new_index`).
    fn patches(&self, new_index: &[usize], name: &str) -> Result<Vec<Patch>, GmshError> {
        let format =
            |section: &str, item: String, problem| format_error(name, section, item, problem);
        let mut groups: BTreeMap<i32, Vec<[usize; 2]>> = BTreeMap::new();
        for &(dim, tag) in self.physical_names.keys() {
            if dim == 1 {
                groups.entry(tag).or_default();
            }
        }
        for tags in self.curve_groups.values() {
            for &tag in tags {
                groups.entry(tag).or_default();
            }
        }
        for &(tag, curve, line) in &self.lines {
            let Some(physical) = self.curve_groups.get(&curve) else {
                continue;
            };
            if physical.is_empty() {
                continue;
            }
            let mut edge = [0; 2];
            for (end, node) in edge.iter_mut().zip(line) {
                let &at = self.node_index.get(&node).ok_or_else(|| {
                    format(
                        "$Elements",
                        format!("element {tag}"),
                        Problem::UnknownNode(node),
                    )
                })?;
                if new_index[at] == usize::MAX {
                    return Err(format(
                        "$Elements",
                        format!("element {tag}"),
                        Problem::LineOffMesh(node),
                    ));
                }
                *end = new_index[at];
            }
            for group in physical {
                groups.entry(*group).or_default().push(edge);
            }
        }
        Ok(groups
            .into_iter()
            .map(|(tag, edges)| {
                let name = self
                    .physical_names
                    .get(&(1, tag))
                    .filter(|n| !n.is_empty())
                    .cloned()
                    .unwrap_or_else(|| format!("physical-{tag}"));
                Patch::new(name, edges)
            })
            .collect())
    }

    /// The mesh's `error`, with the Gmsh tags of the nodes (`kept`: their positions in
    /// `nodes`) and elements it names.
    fn mesh_error(&self, kept: &[usize], error: MeshError, name: &str) -> GmshError {
        let node = |n: usize| self.nodes[kept[n]].0;
        let element = |t: usize| self.triangles[t].0;
        let gmsh_tags = match &error {
            MeshError::NonFiniteNode { node: n, .. } => format!(" (Gmsh node {})", node(*n)),
            MeshError::RepeatedNode { triangle, .. } | MeshError::Degenerate { triangle, .. } => {
                format!(" (Gmsh element {})", element(*triangle))
            }
            MeshError::Duplicate { first, second, .. } => {
                format!(
                    " (Gmsh elements {} and {})",
                    element(*first),
                    element(*second)
                )
            }
            MeshError::NonManifold { edge } | MeshError::NotBoundary { edge, .. } => {
                format!(" (Gmsh nodes {} and {})", node(edge[0]), node(edge[1]))
            }
            _ => String::new(),
        };
        GmshError::Mesh {
            file: name.to_string(),
            error,
            gmsh_tags,
        }
    }
}
