//! Writing a mesh as MSH 4.1 ASCII ([`msh_text`]), so that a mesh made in memory can be run
//! again from a file.

use super::UnwritableName;
use crate::mesh::Mesh;

/// The MSH 4.1 ASCII text of `mesh`, which [`parse_msh`] reads back as the same mesh (nodes,
/// triangles and patches in the same order): one curve entity per patch in a 1D physical
/// group named after it (tags 1, 2, … in the mesh's patch order), and one surface entity,
/// the physical group "floe", holding the triangles. Coordinates are written in Rust's
/// shortest round-trip form, z = 0.
///
/// [`parse_msh`]: super::parse_msh
pub fn msh_text(mesh: &Mesh) -> Result<String, UnwritableName> {
    use std::fmt::Write;
    let patches = mesh.patches();
    if let Some(p) = patches.iter().find(|p| p.name.contains(['"', '\n', '\r'])) {
        return Err(UnwritableName(p.name.clone()));
    }
    let nodes = mesh.nodes();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in nodes {
        for c in 0..2 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let bounds = format!("{:?} {:?} 0 {:?} {:?} 0", lo[0], lo[1], hi[0], hi[1]);
    let (np, n) = (patches.len(), nodes.len());
    // Writing into a String cannot fail.
    let mut out = String::new();
    let _ = writeln!(out, "$MeshFormat\n4.1 0 8\n$EndMeshFormat");
    let _ = writeln!(out, "$PhysicalNames\n{}", np + 1);
    for (k, p) in patches.iter().enumerate() {
        let _ = writeln!(out, "1 {} \"{}\"", k + 1, p.name);
    }
    let _ = writeln!(out, "2 {} \"floe\"\n$EndPhysicalNames", np + 1);
    let _ = writeln!(out, "$Entities\n0 {np} 1 0");
    for k in 0..np {
        let _ = writeln!(out, "{} {bounds} 1 {} 0", k + 1, k + 1);
    }
    let _ = writeln!(out, "1 {bounds} 1 {} 0\n$EndEntities", np + 1);
    let _ = writeln!(out, "$Nodes\n1 {n} 1 {n}\n2 1 0 {n}");
    for k in 1..=n {
        let _ = writeln!(out, "{k}");
    }
    for p in nodes {
        let _ = writeln!(out, "{:?} {:?} 0", p[0], p[1]);
    }
    let edges: usize = patches.iter().map(|p| p.edges.len()).sum();
    let total = edges + mesh.triangles().len();
    let _ = writeln!(out, "$EndNodes\n$Elements\n{} {total} 1 {total}", np + 1);
    let mut tag = 0;
    for (k, p) in patches.iter().enumerate() {
        let _ = writeln!(out, "1 {} 1 {}", k + 1, p.edges.len());
        for [a, b] in &p.edges {
            tag += 1;
            let _ = writeln!(out, "{tag} {} {}", a + 1, b + 1);
        }
    }
    let _ = writeln!(out, "2 1 2 {}", mesh.triangles().len());
    for [a, b, c] in mesh.triangles() {
        tag += 1;
        let _ = writeln!(out, "{tag} {} {} {}", a + 1, b + 1, c + 1);
    }
    out.push_str("$EndElements\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Patch;
    use crate::mesh::gmsh::parse_msh;

    #[test]
    fn a_written_mesh_reads_back_the_same() {
        // A graded, clockwise-given mesh with patches: the text holds every number exactly.
        let nodes = vec![
            [0.0, 0.0],
            [0.1 + 0.2, 0.0],
            [0.3, 1.0 / 3.0],
            [-1e-7, 2.5e8],
        ];
        let triangles = vec![[0, 2, 1], [0, 2, 3]];
        let patches = vec![
            Patch::new("south", vec![[0, 1]]),
            Patch::new("west side", vec![[3, 0]]),
        ];
        let mesh = Mesh::new(nodes, triangles, patches).unwrap();
        let text = msh_text(&mesh).unwrap();
        let back = parse_msh(text.as_bytes(), "written.msh").unwrap();
        assert_eq!(back.nodes(), mesh.nodes());
        assert_eq!(back.triangles(), mesh.triangles());
        assert_eq!(back.patches(), mesh.patches());
        let quoted = Mesh::new(
            mesh.nodes().to_vec(),
            mesh.triangles().to_vec(),
            vec![Patch::new("a\"b", vec![[0, 1]])],
        )
        .unwrap();
        assert_eq!(msh_text(&quoted), Err(UnwritableName("a\"b".to_string())));
    }
}
