//! Reading a floe mesh made by Gmsh: MSH file format 4.1, ASCII or binary; and writing a mesh
//! as MSH 4.1 ASCII ([`msh_text`]), so that a mesh made in memory can be run again from a file.
//!
//! What is kept:
//! - every 3-node triangle (element type 2), whatever physical surface it belongs to: 2D
//!   physical groups are not read (Gmsh writes only the elements of physical groups unless
//!   `Mesh.SaveAll` is set, so a physical surface such as "ice" already selects them);
//! - the nodes those triangles use, renumbered 0, 1, … in the order of `$Nodes`; the other
//!   nodes (geometry points, nodes of lines off the mesh) are dropped, since [`Mesh::new`]
//!   refuses unused nodes. Their z coordinates must all be the same (a plane mesh, normally
//!   z = 0) and are dropped too;
//! - every 1D physical group, as a [`Patch`] named by `$PhysicalNames` (`physical-<tag>` when
//!   the group has no name), made of the 2-node lines (element type 1) of its curves in the
//!   order of `$Elements`. Patches come in the order of their physical tags.
//!
//! Points (element type 15) are skipped; any other element type (quadrangles, second-order
//! triangles, volumes) is refused, naming the type. Partitioned files and MSH versions other
//! than 4.1 are refused; other sections (`$Periodic`, `$NodeData`, …) are skipped.
//!
//! Why a parser of our own rather than the `mshio` crate (0.4.2, checked 2026-12): mshio
//! reads `$Entities`, `$Nodes` and `$Elements` but skips `$PhysicalNames`, so part of the file
//! needed a parser here anyway; it panics on some bad input (a binary header announcing a
//! `size_t` of 3 bytes reaches `unimplemented!`, an `$Elements` section with no elements
//! overflows a subtraction in debug builds); its errors point at bytes, not at the node or
//! element tag; and it brings nom 5, num 0.3 and syn 1 into the build. The part of MSH 4.1
//! that a 2D triangulation needs fits in this module.
//!
//! ASCII files are read line by line, one record (a section header, an entity, a node tag, a
//! node's coordinates, an element) a line, as Gmsh writes them; so a short or long line is
//! reported where it is (Gmsh's own reader, whitespace-blind, would accept a record split
//! over two lines; this one does not). Binary files read the same records as raw numbers in the
//! byte order the file announces, with the section markers and `$PhysicalNames` in ASCII.
//!
//! The entry points are [`parse_msh`] (a file's bytes; [`crate::io::input::read_msh`] reads
//! a file on disk) and
//! [`msh_text`] for writing. The files: `records.rs` (a position in the bytes and one record,
//! ASCII or binary), `sections.rs` (the file's sections in order: `$MeshFormat`, `$Nodes`,
//! `$Elements`), `physical.rs` (`$PhysicalNames` and `$Entities`: the physical groups),
//! `conversion.rs` (what was read into a [`Mesh`]) and `write.rs` ([`msh_text`]).
//!
//! [`Patch`]: super::Patch

mod conversion;
mod physical;
mod records;
mod sections;
#[cfg(test)]
mod tests;
mod write;

pub use write::msh_text;

use super::{Mesh, MeshError};
use sections::File;

/// Why a Gmsh file could not be read as a [`Mesh`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GmshError {
    /// The file could not be read from disk.
    #[error("cannot read {file}: {message}")]
    Read { file: String, message: String },
    /// The bytes are not an MSH 4.1 file this reader accepts: `section` is the section
    /// (`$Nodes`, …) and `item` the record in it (`node 17`, `element 1234`, …).
    #[error("{file}: {section}, {item}: {problem}")]
    Format {
        file: String,
        section: String,
        item: String,
        problem: Problem,
    },
    /// The triangles and patches do not make a valid mesh. `error` counts nodes and triangles
    /// from 0 in the mesh's own numbering; `gmsh_tags` names the same items by their Gmsh
    /// tags (empty when the error names none).
    #[error("{file}: {error}{gmsh_tags}")]
    Mesh {
        file: String,
        error: MeshError,
        gmsh_tags: String,
    },
}

/// Why a mesh cannot be written as an MSH file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("patch `{0}`: a name with a double quote or a line break cannot be written to a Gmsh file")]
pub struct UnwritableName(pub String);

/// What is wrong with one record of an MSH file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    #[error("the file ends before the {0}")]
    Truncated(&'static str),
    #[error("the line ends before the {0}")]
    LineEnds(&'static str),
    #[error("expected {expected}, found `{found}`")]
    Expected { expected: String, found: String },
    #[error("unexpected `{0}` after the last value of the line")]
    Trailing(String),
    #[error(
        "MSH version {0} is not supported, only 4.1 (write it with `gmsh -format msh41`, or File > Export in the GUI)"
    )]
    Version(String),
    #[error("the file type is {0}, expected 0 (ASCII) or 1 (binary)")]
    FileType(String),
    #[error("size_t of {0} bytes is not supported (only 4 or 8)")]
    SizeT(String),
    #[error("the endianness test value is neither 1 in little- nor in big-endian byte order")]
    Endianness,
    #[error("the section appears twice")]
    Repeated,
    #[error("there is no {0} section")]
    Missing(&'static str),
    #[error("no `{0}` line closes the section")]
    Unterminated(String),
    #[error("partitioned meshes are not supported (mesh without partitions, or join them first)")]
    Partitioned,
    #[error("the physical name `{0}` is not in double quotes")]
    Unquoted(String),
    #[error("the parametric flag is {0}, expected 0 or 1")]
    Parametric(i32),
    #[error(
        "element type {code} ({}) is not supported: only 3-node triangles (type 2), 2-node lines (type 1) and points (type 15)",
        element_type_name(*.code)
    )]
    ElementType { code: i32 },
    #[error("node tag {0} appears twice")]
    DuplicateNode(u64),
    #[error("uses node {0}, which is not in $Nodes")]
    UnknownNode(u64),
    #[error(
        "a line of a physical curve uses node {0}, which belongs to no triangle (the curve is not on the meshed surface)"
    )]
    LineOffMesh(u64),
    #[error("z = {z} differs from z = {first} of the first node: the mesh is not plane")]
    NotPlane { z: f64, first: f64 },
    #[error("the section header announces {announced} {what}, the blocks hold {found}")]
    Count {
        what: &'static str,
        announced: u64,
        found: u64,
    },
}

/// Gmsh's name of an element type (its numbering of `GmshDefines.h`), for messages.
fn element_type_name(code: i32) -> &'static str {
    match code {
        1 => "2-node line",
        2 => "3-node triangle",
        3 => "4-node quadrangle",
        4 => "4-node tetrahedron",
        5 => "8-node hexahedron",
        6 => "6-node prism",
        7 => "5-node pyramid",
        8 => "3-node second-order line",
        9 => "6-node second-order triangle",
        10 => "9-node second-order quadrangle",
        11 => "10-node second-order tetrahedron",
        12 => "27-node second-order hexahedron",
        13 => "18-node second-order prism",
        14 => "14-node second-order pyramid",
        15 => "1-node point",
        16 => "8-node second-order quadrangle",
        17 => "20-node second-order hexahedron",
        18 => "15-node second-order prism",
        19 => "13-node second-order pyramid",
        20 => "9-node incomplete third-order triangle",
        21 => "10-node third-order triangle",
        _ => "unknown to this reader",
    }
}

/// Reads the bytes of an MSH 4.1 file (ASCII or binary) into a mesh; `name` names the file
/// in errors. See the module documentation for what is kept.
pub fn parse_msh(bytes: &[u8], name: &str) -> Result<Mesh, GmshError> {
    let file = File::parse(bytes).map_err(|f| GmshError::Format {
        file: name.to_string(),
        section: f.section,
        item: f.item,
        problem: f.problem,
    })?;
    file.into_mesh(name)
}
