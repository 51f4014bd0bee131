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
//! that a 2D triangulation needs fits in this file.
//!
//! ASCII files are read line by line, one record (a section header, an entity, a node tag, a
//! node's coordinates, an element) a line, as Gmsh writes them; so a short or long line is
//! reported where it is (Gmsh's own reader, whitespace-blind, would accept a record split
//! over two lines; this one does not). Binary files read the same records as raw numbers in the
//! byte order the file announces, with the section markers and `$PhysicalNames` in ASCII.

use super::{Mesh, MeshError, Patch};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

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

/// Reads the MSH 4.1 file at `path` (ASCII or binary) into a mesh; see the module
/// documentation for what is kept.
pub fn read_msh(path: &Path) -> Result<Mesh, GmshError> {
    let file = path.display().to_string();
    let bytes =
        crate::io::input::read_bytes(path, crate::io::input::DATA_LIMIT).map_err(|message| {
            GmshError::Read {
                file: file.clone(),
                message,
            }
        })?;
    parse_msh(&bytes, &file)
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

/// A problem and where it is, before the file's name is added.
struct Fault {
    section: String,
    item: String,
    problem: Problem,
}

fn fault(section: &str, item: impl Into<String>, problem: Problem) -> Fault {
    Fault {
        section: section.to_string(),
        item: item.into(),
        problem,
    }
}

/// At most 40 characters of `bytes`, for messages.
fn shown(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let mut out: String = text.chars().take(40).collect();
    if text.chars().nth(40).is_some() {
        out.push('…');
    }
    out
}

/// The byte order and `size_t` width of a binary file; ASCII files have none.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary { little_endian: bool, size_t: usize },
}

/// A position in the file's bytes.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn skip_whitespace(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn at_end(&mut self) -> bool {
        self.skip_whitespace();
        self.pos >= self.bytes.len()
    }

    /// The next line that is not blank, without its line break; `None` at the end.
    fn line(&mut self) -> Option<&'a [u8]> {
        if self.at_end() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let len = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos += (len + 1).min(rest.len());
        Some(&rest[..len])
    }

    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.pos.checked_add(n)?;
        let out = self.bytes.get(self.pos..end)?;
        self.pos = end;
        Some(out)
    }

    /// Moves past the line `marker` that starts a line (at or after the cursor).
    fn skip_past_line(&mut self, marker: &[u8]) -> bool {
        let mut from = self.pos;
        while let Some(k) = self.bytes[from..]
            .windows(marker.len())
            .position(|w| w == marker)
        {
            let at = from + k;
            let after = at + marker.len();
            let starts_line = at == 0 || self.bytes[at - 1] == b'\n';
            let ends_line = self
                .bytes
                .get(after)
                .is_none_or(|b| b.is_ascii_whitespace());
            if starts_line && ends_line {
                self.pos = after;
                return true;
            }
            from = at + 1;
        }
        false
    }
}

/// One record: in ASCII the values of one line, in binary the next raw values.
struct Record<'c, 'a> {
    cursor: &'c mut Cursor<'a>,
    encoding: Encoding,
    line: &'a [u8],
}

impl<'c, 'a> Record<'c, 'a> {
    /// The next record; `what` names it if the file ends first.
    fn next(
        cursor: &'c mut Cursor<'a>,
        encoding: Encoding,
        what: &'static str,
    ) -> Result<Record<'c, 'a>, Problem> {
        let line = match encoding {
            Encoding::Ascii => cursor.line().ok_or(Problem::Truncated(what))?,
            Encoding::Binary { .. } => &[],
        };
        Ok(Record {
            cursor,
            encoding,
            line,
        })
    }

    /// The next whitespace-separated token of an ASCII line.
    fn token(&mut self, what: &'static str) -> Result<&'a [u8], Problem> {
        let start = self
            .line
            .iter()
            .position(|b| !b.is_ascii_whitespace())
            .ok_or(Problem::LineEnds(what))?;
        let rest = &self.line[start..];
        let len = rest
            .iter()
            .position(|b| b.is_ascii_whitespace())
            .unwrap_or(rest.len());
        self.line = &rest[len..];
        Ok(&rest[..len])
    }

    fn ascii<T: std::str::FromStr>(
        &mut self,
        what: &'static str,
        expected: &str,
    ) -> Result<T, Problem> {
        let token = self.token(what)?;
        std::str::from_utf8(token)
            .ok()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| Problem::Expected {
                expected: format!("{expected} for the {what}"),
                found: shown(token),
            })
    }

    fn raw<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], Problem> {
        let bytes = self.cursor.take(N).ok_or(Problem::Truncated(what))?;
        let mut out = [0; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    /// An unsigned integer (`size_t`).
    fn size(&mut self, what: &'static str) -> Result<u64, Problem> {
        match self.encoding {
            Encoding::Ascii => self.ascii(what, "an unsigned integer"),
            Encoding::Binary {
                little_endian,
                size_t: 4,
            } => {
                let b = self.raw::<4>(what)?;
                Ok(u64::from(if little_endian {
                    u32::from_le_bytes(b)
                } else {
                    u32::from_be_bytes(b)
                }))
            }
            Encoding::Binary { little_endian, .. } => {
                let b = self.raw::<8>(what)?;
                Ok(if little_endian {
                    u64::from_le_bytes(b)
                } else {
                    u64::from_be_bytes(b)
                })
            }
        }
    }

    /// A count: a `size_t` that must also fit a `usize`.
    fn count(&mut self, what: &'static str) -> Result<usize, Problem> {
        let n = self.size(what)?;
        usize::try_from(n).map_err(|_| Problem::Expected {
            expected: format!("a count that fits in memory for the {what}"),
            found: n.to_string(),
        })
    }

    /// A signed 4-byte integer (`int`).
    fn int(&mut self, what: &'static str) -> Result<i32, Problem> {
        match self.encoding {
            Encoding::Ascii => self.ascii(what, "an integer"),
            Encoding::Binary { little_endian, .. } => {
                let b = self.raw::<4>(what)?;
                Ok(if little_endian {
                    i32::from_le_bytes(b)
                } else {
                    i32::from_be_bytes(b)
                })
            }
        }
    }

    /// An 8-byte float (`double`).
    fn float(&mut self, what: &'static str) -> Result<f64, Problem> {
        match self.encoding {
            Encoding::Ascii => self.ascii(what, "a number"),
            Encoding::Binary { little_endian, .. } => {
                let b = self.raw::<8>(what)?;
                Ok(if little_endian {
                    f64::from_le_bytes(b)
                } else {
                    f64::from_be_bytes(b)
                })
            }
        }
    }

    /// Checks that an ASCII line holds nothing more.
    fn end(mut self) -> Result<(), Problem> {
        match self.token("end") {
            Ok(extra) => Err(Problem::Trailing(shown(extra))),
            Err(_) => Ok(()),
        }
    }
}

/// The parts of an MSH file a 2D mesh needs, in Gmsh's tags.
#[derive(Default)]
struct File {
    /// Name of each physical group, by (dimension, physical tag).
    physical_names: HashMap<(i32, i32), String>,
    /// Physical tags of each curve entity.
    curve_groups: HashMap<i32, Vec<i32>>,
    /// (node tag, coordinates) in the order of `$Nodes`.
    nodes: Vec<(u64, [f64; 3])>,
    /// Position in `nodes` of each node tag.
    node_index: HashMap<u64, usize>,
    /// (element tag, node tags) of each 3-node triangle.
    triangles: Vec<(u64, [u64; 3])>,
    /// (element tag, curve entity tag, node tags) of each 2-node line.
    lines: Vec<(u64, i32, [u64; 2])>,
}

impl File {
    fn parse(bytes: &[u8]) -> Result<File, Fault> {
        let mut cursor = Cursor { bytes, pos: 0 };
        let encoding = read_header(&mut cursor)?;
        let mut file = File::default();
        let mut seen: Vec<String> = Vec::new();
        while let Some(line) = cursor.line() {
            let header = line.trim_ascii();
            let name = match header.strip_prefix(b"$") {
                Some(name) if !name.is_empty() && !name.starts_with(b"End") => {
                    String::from_utf8_lossy(name).into_owned()
                }
                _ => {
                    return Err(fault(
                        "between sections",
                        "a line",
                        Problem::Expected {
                            expected: "a section header such as `$Nodes`".into(),
                            found: shown(header),
                        },
                    ));
                }
            };
            let section = format!("${name}");
            if seen.contains(&name) {
                return Err(fault(&section, "its header", Problem::Repeated));
            }
            seen.push(name.clone());
            match name.as_str() {
                "MeshFormat" => return Err(fault(&section, "its header", Problem::Repeated)),
                "PhysicalNames" => file.read_physical_names(&mut cursor)?,
                "Entities" => file.read_entities(&mut cursor, encoding)?,
                "PartitionedEntities" => {
                    return Err(fault(&section, "its header", Problem::Partitioned));
                }
                "Nodes" => file.read_nodes(&mut cursor, encoding)?,
                "Elements" => file.read_elements(&mut cursor, encoding)?,
                _ => {
                    let end = format!("$End{name}");
                    if !cursor.skip_past_line(end.as_bytes()) {
                        return Err(fault(&section, "its end", Problem::Unterminated(end)));
                    }
                    continue;
                }
            }
            expect_end(&mut cursor, &name)?;
        }
        for (name, what) in [("Nodes", "$Nodes"), ("Elements", "$Elements")] {
            if !seen.iter().any(|s| s == name) {
                return Err(fault("the file", "its sections", Problem::Missing(what)));
            }
        }
        Ok(file)
    }

    /// `$PhysicalNames`, ASCII even in binary files: a count, then `dim tag "name"` lines.
    fn read_physical_names(&mut self, cursor: &mut Cursor) -> Result<(), Fault> {
        const SECTION: &str = "$PhysicalNames";
        let mut head = Record::next(cursor, Encoding::Ascii, "number of names")
            .map_err(|p| fault(SECTION, "its count", p))?;
        let count = head
            .count("number of names")
            .and_then(|n| head.end().map(|()| n))
            .map_err(|p| fault(SECTION, "its count", p))?;
        for k in 0..count {
            let item = || format!("name {} of {count}", k + 1);
            let mut record = Record::next(cursor, Encoding::Ascii, "physical name")
                .map_err(|p| fault(SECTION, item(), p))?;
            let dim = record
                .int("dimension")
                .map_err(|p| fault(SECTION, item(), p))?;
            let tag = record
                .int("physical tag")
                .map_err(|p| fault(SECTION, item(), p))?;
            let text = record.line.trim_ascii();
            let quoted = text
                .strip_prefix(b"\"")
                .and_then(|t| t.strip_suffix(b"\""))
                .filter(|_| text.len() >= 2)
                .ok_or_else(|| {
                    fault(
                        SECTION,
                        format!("physical group {tag} of dimension {dim}"),
                        Problem::Unquoted(shown(text)),
                    )
                })?;
            self.physical_names
                .insert((dim, tag), String::from_utf8_lossy(quoted).into_owned());
        }
        Ok(())
    }

    /// `$Entities`: points, curves, surfaces and volumes with their physical tags. Only the
    /// curves' physical tags are kept.
    fn read_entities(&mut self, cursor: &mut Cursor, encoding: Encoding) -> Result<(), Fault> {
        const SECTION: &str = "$Entities";
        const KINDS: [(&str, &str); 4] = [
            ("point", "number of points"),
            ("curve", "number of curves"),
            ("surface", "number of surfaces"),
            ("volume", "number of volumes"),
        ];
        let mut counts = [0; 4];
        let mut head = Record::next(cursor, encoding, "numbers of entities")
            .map_err(|p| fault(SECTION, "its counts", p))?;
        for (count, (_, what)) in counts.iter_mut().zip(KINDS) {
            *count = head
                .count(what)
                .map_err(|p| fault(SECTION, "its counts", p))?;
        }
        head.end().map_err(|p| fault(SECTION, "its counts", p))?;
        for (dim, (&count, (kind, _))) in counts.iter().zip(KINDS).enumerate() {
            for k in 0..count {
                let mut item = format!("{kind} {} of {count}", k + 1);
                let read = |record: &mut Record, item: &mut String| -> Result<_, Problem> {
                    let tag = record.int("entity tag")?;
                    *item = format!("{kind} {tag}");
                    // A point has its coordinates, the others their bounding box.
                    for _ in 0..if dim == 0 { 3 } else { 6 } {
                        record.float("coordinates")?;
                    }
                    let physical = record.count("number of physical tags")?;
                    let mut tags = Vec::new();
                    for _ in 0..physical {
                        tags.push(record.int("physical tag")?);
                    }
                    if dim > 0 {
                        let bounding = record.count("number of bounding entities")?;
                        for _ in 0..bounding {
                            record.int("bounding entity tag")?;
                        }
                    }
                    Ok((tag, tags))
                };
                let (tag, tags) = Record::next(cursor, encoding, "entity")
                    .and_then(|mut record| {
                        let out = read(&mut record, &mut item)?;
                        record.end().map(|()| out)
                    })
                    .map_err(|p| fault(SECTION, item.clone(), p))?;
                if dim == 1 {
                    self.curve_groups.insert(tag, tags);
                }
            }
        }
        Ok(())
    }

    /// `$Nodes`: blocks of node tags followed by their coordinates.
    fn read_nodes(&mut self, cursor: &mut Cursor, encoding: Encoding) -> Result<(), Fault> {
        const SECTION: &str = "$Nodes";
        let [blocks, announced] = read_section_head(cursor, encoding, SECTION, "nodes")?;
        let mut found = 0u64;
        for b in 0..blocks {
            let mut block = format!("node block {} of {blocks}", b + 1);
            let (dim, parametric, count) = Record::next(cursor, encoding, "node block")
                .and_then(|mut record| {
                    let dim = record.int("entity dimension")?;
                    let entity = record.int("entity tag")?;
                    block = format!("the node block of entity {entity} (dimension {dim})");
                    let parametric = record.int("parametric flag")?;
                    let count = record.count("number of nodes in the block")?;
                    record.end()?;
                    match parametric {
                        0 | 1 => Ok((dim, parametric == 1, count)),
                        p => Err(Problem::Parametric(p)),
                    }
                })
                .map_err(|p| fault(SECTION, block.clone(), p))?;
            let mut tags = Vec::new();
            for k in 0..count {
                let item = || format!("node {} of {count} in {block}", k + 1);
                let tag = Record::next(cursor, encoding, "node tag")
                    .and_then(|mut record| {
                        let tag = record.size("node tag")?;
                        record.end().map(|()| tag)
                    })
                    .map_err(|p| fault(SECTION, item(), p))?;
                if self.node_index.insert(tag, self.nodes.len()).is_some() {
                    return Err(fault(SECTION, item(), Problem::DuplicateNode(tag)));
                }
                self.nodes.push((tag, [0.0; 3]));
                tags.push(tag);
            }
            // Parametric nodes carry as many parametric coordinates as their entity's
            // dimension after x, y, z (MSH 4.1 reference); they are read and dropped.
            let extra = if parametric { dim.clamp(0, 3) } else { 0 };
            let first = self.nodes.len() - tags.len();
            for (k, &tag) in tags.iter().enumerate() {
                let xyz = Record::next(cursor, encoding, "node coordinates")
                    .and_then(|mut record| {
                        let xyz = [
                            record.float("x coordinate")?,
                            record.float("y coordinate")?,
                            record.float("z coordinate")?,
                        ];
                        for _ in 0..extra {
                            record.float("parametric coordinate")?;
                        }
                        record.end().map(|()| xyz)
                    })
                    .map_err(|p| fault(SECTION, format!("node {tag}"), p))?;
                self.nodes[first + k].1 = xyz;
            }
            found += count as u64;
        }
        if found != announced {
            return Err(fault(
                SECTION,
                "its header",
                Problem::Count {
                    what: "nodes",
                    announced,
                    found,
                },
            ));
        }
        Ok(())
    }

    /// `$Elements`: blocks of elements of one type on one entity.
    fn read_elements(&mut self, cursor: &mut Cursor, encoding: Encoding) -> Result<(), Fault> {
        const SECTION: &str = "$Elements";
        let [blocks, announced] = read_section_head(cursor, encoding, SECTION, "elements")?;
        let mut found = 0u64;
        for b in 0..blocks {
            let mut block = format!("element block {} of {blocks}", b + 1);
            let (entity, code, count) = Record::next(cursor, encoding, "element block")
                .and_then(|mut record| {
                    let dim = record.int("entity dimension")?;
                    let entity = record.int("entity tag")?;
                    block = format!("the element block of entity {entity} (dimension {dim})");
                    let code = record.int("element type")?;
                    let count = record.count("number of elements in the block")?;
                    record.end()?;
                    Ok((entity, code, count))
                })
                .map_err(|p| fault(SECTION, block.clone(), p))?;
            let nodes_per_element = match code {
                15 => 1,
                1 => 2,
                2 => 3,
                code => return Err(fault(SECTION, block, Problem::ElementType { code })),
            };
            for k in 0..count {
                // The element's tag once read: errors name the element by it.
                let mut read_tag = None;
                let (tag, nodes) = Record::next(cursor, encoding, "element")
                    .and_then(|mut record| {
                        let tag = record.size("element tag")?;
                        read_tag = Some(tag);
                        let mut nodes = [0u64; 3];
                        for node in &mut nodes[..nodes_per_element] {
                            *node = record.size("node tag of the element")?;
                        }
                        record.end().map(|()| (tag, nodes))
                    })
                    .map_err(|p| {
                        let item = match read_tag {
                            Some(tag) => format!("element {tag}"),
                            None => format!("element {} of {count} in {block}", k + 1),
                        };
                        fault(SECTION, item, p)
                    })?;
                match code {
                    1 => self.lines.push((tag, entity, [nodes[0], nodes[1]])),
                    2 => self.triangles.push((tag, nodes)),
                    _ => {}
                }
            }
            found += count as u64;
        }
        if found != announced {
            return Err(fault(
                SECTION,
                "its header",
                Problem::Count {
                    what: "elements",
                    announced,
                    found,
                },
            ));
        }
        Ok(())
    }

    /// The mesh of the triangles, their nodes and the 1D physical groups.
    fn into_mesh(self, name: &str) -> Result<Mesh, GmshError> {
        let format = |section: &str, item: String, problem| GmshError::Format {
            file: name.to_string(),
            section: section.to_string(),
            item,
            problem,
        };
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
        // A plane mesh to round-off: Gmsh writes coordinates with 16 significant digits, so
        // nodes computed on a plane z = c differ from c by a few 1e-16 of the floe's size.
        let extent = |axis: usize| {
            let values = kept.iter().map(|&at| self.nodes[at].1[axis]);
            values.clone().fold(f64::NEG_INFINITY, f64::max) - values.fold(f64::INFINITY, f64::min)
        };
        if let Some(&first_at) = kept.first() {
            let first = self.nodes[first_at].1[2];
            let tolerance = 1e-9 * extent(0).max(extent(1)).max(first.abs());
            for &at in &kept {
                let (tag, [_, _, z]) = self.nodes[at];
                // False for a NaN z (or first z) too: those are refused here.
                let in_plane = (z - first).abs() <= tolerance;
                if !in_plane {
                    return Err(format(
                        "$Nodes",
                        format!("node {tag}"),
                        Problem::NotPlane { z, first },
                    ));
                }
            }
        }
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
        let patches = groups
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
            .collect();
        Mesh::new(nodes, triangles, patches).map_err(|error| {
            let node = |n: usize| self.nodes[kept[n]].0;
            let element = |t: usize| self.triangles[t].0;
            let gmsh_tags = match &error {
                MeshError::NonFiniteNode { node: n, .. } => format!(" (Gmsh node {})", node(*n)),
                MeshError::RepeatedNode { triangle, .. }
                | MeshError::Degenerate { triangle, .. } => {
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
        })
    }
}

/// `$MeshFormat`: the version (4.1), the file type and the size of `size_t`; in a binary
/// file also the integer 1 that tells the byte order.
fn read_header(cursor: &mut Cursor) -> Result<Encoding, Fault> {
    const SECTION: &str = "$MeshFormat";
    let first = cursor.line().unwrap_or_default().trim_ascii();
    if first != b"$MeshFormat" {
        return Err(fault(
            "the file",
            "its first line",
            Problem::Expected {
                expected: "`$MeshFormat` (an MSH file)".into(),
                found: shown(first),
            },
        ));
    }
    let fail = |p| fault(SECTION, "the format line", p);
    let mut record = Record::next(cursor, Encoding::Ascii, "format line").map_err(fail)?;
    let version = record.token("version").map_err(fail)?;
    if version != b"4.1" {
        return Err(fail(Problem::Version(shown(version))));
    }
    let file_type = record.token("file type").map_err(fail)?;
    let size_t = record.token("data size").map_err(fail)?;
    record.end().map_err(fail)?;
    let size_t = match size_t {
        b"4" => 4,
        b"8" => 8,
        other => return Err(fail(Problem::SizeT(shown(other)))),
    };
    let encoding = match file_type {
        b"0" => Encoding::Ascii,
        b"1" => {
            let test = cursor
                .take(4)
                .ok_or_else(|| fail(Problem::Truncated("endianness test value")))?;
            let test = [test[0], test[1], test[2], test[3]];
            let little_endian = match (i32::from_le_bytes(test), i32::from_be_bytes(test)) {
                (1, _) => true,
                (_, 1) => false,
                _ => return Err(fail(Problem::Endianness)),
            };
            Encoding::Binary {
                little_endian,
                size_t,
            }
        }
        other => return Err(fail(Problem::FileType(shown(other)))),
    };
    expect_end(cursor, "MeshFormat")?;
    Ok(encoding)
}

/// The first record of `$Nodes` and `$Elements`: number of blocks, number of items, smallest
/// and largest tag (the tags are not needed: they are checked item by item).
fn read_section_head(
    cursor: &mut Cursor,
    encoding: Encoding,
    section: &str,
    what: &'static str,
) -> Result<[u64; 2], Fault> {
    Record::next(cursor, encoding, "section header")
        .and_then(|mut record| {
            let blocks = record.size("number of blocks")?;
            let count = record.size(if what == "nodes" {
                "number of nodes"
            } else {
                "number of elements"
            })?;
            record.size("smallest tag")?;
            record.size("largest tag")?;
            record.end().map(|()| [blocks, count])
        })
        .map_err(|p| fault(section, "its header", p))
}

/// The `$End<name>` line that closes a section.
fn expect_end(cursor: &mut Cursor, name: &str) -> Result<(), Fault> {
    let expected = format!("$End{name}");
    let section = format!("${name}");
    match cursor.line() {
        Some(line) if line.trim_ascii() == expected.as_bytes() => Ok(()),
        Some(line) => Err(fault(
            &section,
            "its end",
            Problem::Expected {
                expected: format!("`{expected}`"),
                found: shown(line.trim_ascii()),
            },
        )),
        None => Err(fault(
            &section,
            "its end",
            Problem::Truncated("end of the section"),
        )),
    }
}

/// The MSH 4.1 ASCII text of `mesh`, which [`parse_msh`] reads back as the same mesh (nodes,
/// triangles and patches in the same order): one curve entity per patch in a 1D physical
/// group named after it (tags 1, 2, … in the mesh's patch order), and one surface entity,
/// the physical group "floe", holding the triangles. Coordinates are written in Rust's
/// shortest round-trip form, z = 0.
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

    /// A value of an MSH record: `size_t`, `int` or `double`.
    #[derive(Clone, Copy)]
    enum V {
        S(u64),
        I(i32),
        F(f64),
    }
    use V::{F, I, S};

    /// The sections of a small MSH 4.1 file: the unit square of nodes 1–4 split into
    /// elements 3 (counter-clockwise) and 4 (clockwise), its bottom side (curve 1) in the
    /// physical group 1 "bottom", its right side (curve 2) in the unnamed group 7, and a
    /// geometry point (node 10, element 5) off the surface. All nodes at height `z`.
    fn square_sections(z: f64) -> Vec<(&'static str, Vec<Vec<V>>)> {
        let box6 = |a: [f64; 2], b: [f64; 2]| [F(a[0]), F(a[1]), F(z), F(b[0]), F(b[1]), F(z)];
        let curve = |tag, a, b, group| {
            let mut r = vec![I(tag)];
            r.extend(box6(a, b));
            r.extend([S(1), I(group), S(0)]);
            r
        };
        let mut surface = vec![I(1)];
        surface.extend(box6([0.0, 0.0], [1.0, 1.0]));
        surface.extend([S(0), S(2), I(1), I(2)]);
        let xyz = |x, y| vec![F(x), F(y), F(z)];
        vec![
            (
                "Entities",
                vec![
                    vec![S(1), S(2), S(1), S(0)],
                    vec![I(10), F(5.0), F(5.0), F(z), S(0)],
                    curve(1, [0.0, 0.0], [1.0, 0.0], 1),
                    curve(2, [1.0, 0.0], [1.0, 1.0], 7),
                    surface,
                ],
            ),
            (
                "Nodes",
                vec![
                    vec![S(2), S(5), S(1), S(10)],
                    vec![I(0), I(10), I(0), S(1)],
                    vec![S(10)],
                    xyz(5.0, 5.0),
                    vec![I(2), I(1), I(0), S(4)],
                    vec![S(1)],
                    vec![S(2)],
                    vec![S(3)],
                    vec![S(4)],
                    xyz(0.0, 0.0),
                    xyz(1.0, 0.0),
                    xyz(1.0, 1.0),
                    xyz(0.0, 1.0),
                ],
            ),
            (
                "Elements",
                vec![
                    vec![S(4), S(5), S(1), S(5)],
                    vec![I(0), I(10), I(15), S(1)],
                    vec![S(5), S(10)],
                    vec![I(1), I(1), I(1), S(1)],
                    vec![S(1), S(1), S(2)],
                    vec![I(1), I(2), I(1), S(1)],
                    vec![S(2), S(2), S(3)],
                    vec![I(2), I(1), I(2), S(2)],
                    vec![S(3), S(1), S(2), S(3)],
                    vec![S(4), S(1), S(4), S(3)],
                ],
            ),
        ]
    }

    /// The bytes of an MSH 4.1 file of `sections`: ASCII, or binary in the given byte order.
    fn write_msh(sections: &[(&str, Vec<Vec<V>>)], binary: Option<bool>) -> Vec<u8> {
        let mut out = Vec::new();
        match binary {
            None => out.extend(b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"),
            Some(little) => {
                out.extend(b"$MeshFormat\n4.1 1 8\n");
                out.extend(if little {
                    1i32.to_le_bytes()
                } else {
                    1i32.to_be_bytes()
                });
                out.extend(b"\n$EndMeshFormat\n");
            }
        }
        out.extend(b"$PhysicalNames\n2\n1 1 \"bottom\"\n2 3 \"ice\"\n$EndPhysicalNames\n");
        for (name, records) in sections {
            out.extend(format!("${name}\n").bytes());
            for record in records {
                match binary {
                    None => {
                        let text: Vec<String> = record
                            .iter()
                            .map(|v| match v {
                                S(s) => s.to_string(),
                                I(i) => i.to_string(),
                                F(f) => f.to_string(),
                            })
                            .collect();
                        out.extend(text.join(" ").bytes());
                        out.push(b'\n');
                    }
                    Some(little) => {
                        for v in record {
                            match (v, little) {
                                (S(s), true) => out.extend(s.to_le_bytes()),
                                (S(s), false) => out.extend(s.to_be_bytes()),
                                (I(i), true) => out.extend(i.to_le_bytes()),
                                (I(i), false) => out.extend(i.to_be_bytes()),
                                (F(f), true) => out.extend(f.to_le_bytes()),
                                (F(f), false) => out.extend(f.to_be_bytes()),
                            }
                        }
                    }
                }
            }
            if binary.is_some() {
                out.push(b'\n');
            }
            out.extend(format!("$End{name}\n").bytes());
        }
        out
    }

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

    fn square_ascii() -> String {
        String::from_utf8(write_msh(&square_sections(0.0), None)).expect("ASCII")
    }

    fn refused(text: &str) -> GmshError {
        parse_msh(text.as_bytes(), "square.msh").expect_err("refused")
    }

    /// The problem of a format error, with its section and item.
    fn problem(error: GmshError) -> (String, String, Problem) {
        match error {
            GmshError::Format {
                section,
                item,
                problem,
                ..
            } => (section, item, problem),
            other => panic!("not a format error: {other}"),
        }
    }

    fn same_mesh(a: &Mesh, b: &Mesh) -> bool {
        a.nodes() == b.nodes() && a.triangles() == b.triangles() && a.patches() == b.patches()
    }

    #[test]
    fn the_square_drops_the_geometry_point_and_names_its_patches() {
        let mesh = parse_msh(square_ascii().as_bytes(), "square.msh").expect("valid");
        // Node 10 belongs to no triangle: nodes 1–4 become 0–3.
        assert_eq!(
            mesh.nodes(),
            &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        );
        // Element 4 (1, 4, 3) is clockwise: Mesh::new turns it.
        assert_eq!(mesh.triangles(), &[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(mesh.reoriented(), 1);
        // The named group keeps its name, the unnamed one is called by its tag; the 2D group
        // "ice" is not a patch.
        assert_eq!(
            mesh.patches(),
            &[
                Patch::new("bottom", vec![[0, 1]]),
                Patch::new("physical-7", vec![[1, 2]]),
            ]
        );
    }

    #[test]
    fn ascii_and_binary_in_either_byte_order_give_the_same_square() {
        let ascii = parse_msh(square_ascii().as_bytes(), "square.msh").expect("ASCII");
        for little in [true, false] {
            let bytes = write_msh(&square_sections(0.0), Some(little));
            let binary = parse_msh(&bytes, "square.msh").expect("binary");
            assert!(same_mesh(&ascii, &binary), "little endian: {little}");
        }
    }

    #[test]
    fn a_constant_height_is_dropped_a_varying_one_refused_naming_the_node() {
        let raised = write_msh(&square_sections(3.5), None);
        let mesh = parse_msh(&raised, "square.msh").expect("a plane at z = 3.5");
        assert_eq!(mesh.nodes()[2], [1.0, 1.0]);
        let tilted = square_ascii().replace("\n1 1 0\n", "\n1 1 0.5\n");
        let (section, item, problem) = problem(refused(&tilted));
        assert_eq!((section.as_str(), item.as_str()), ("$Nodes", "node 3"));
        assert_eq!(problem, Problem::NotPlane { z: 0.5, first: 0.0 });
        // The dropped geometry point may lie off the plane.
        let point_above = square_ascii().replace("\n5 5 0\n", "\n5 5 9\n");
        assert!(parse_msh(point_above.as_bytes(), "square.msh").is_ok());
    }

    #[test]
    fn other_versions_and_element_types_are_refused_naming_them() {
        let old = refused(&square_ascii().replace("4.1 0 8", "2.2 0 8"));
        let message = old.to_string();
        assert!(message.starts_with("square.msh: $MeshFormat"), "{message}");
        assert!(message.contains("MSH version 2.2 is not supported, only 4.1"));
        assert_eq!(problem(old).2, Problem::Version("2.2".into()));

        let quad = square_ascii().replace("2 1 2 2\n3 1 2 3\n4 1 4 3\n", "2 1 3 1\n3 1 2 3 4\n");
        let quad = refused(&quad.replace("4 5 1 5", "4 4 1 5"));
        assert!(
            quad.to_string()
                .contains("element type 3 (4-node quadrangle)")
        );
        let (section, item, problem) = problem(quad);
        assert_eq!(section, "$Elements");
        assert_eq!(item, "the element block of entity 1 (dimension 2)");
        assert_eq!(problem, Problem::ElementType { code: 3 });

        let second_order = square_ascii().replace("2 1 2 2\n", "2 1 9 2\n");
        assert!(
            refused(&second_order)
                .to_string()
                .contains("element type 9 (6-node second-order triangle) is not supported")
        );
    }

    #[test]
    fn bad_records_are_refused_naming_the_element_or_node() {
        let base = square_ascii();
        let cases = [
            ("3 1 2 3\n", "3 1 2 99\n", "$Elements", "element 3"),
            ("3 1 2 3\n", "3 1 2\n", "$Elements", "element 3"),
            ("3 1 2 3\n", "3 1 2 3 4\n", "$Elements", "element 3"),
            ("\n1 0 0\n", "\n1 zero 0\n", "$Nodes", "node 2"),
            (
                "\n2\n3\n",
                "\n2\n1\n",
                "$Nodes",
                "node 3 of 4 in the node block of entity 1 (dimension 2)",
            ),
            ("2 5 1 10", "2 6 1 10", "$Nodes", "its header"),
            (
                "1 1 \"bottom\"",
                "1 1 bottom",
                "$PhysicalNames",
                "physical group 1 of dimension 1",
            ),
            ("$EndNodes\n", "", "$Nodes", "its end"),
            (
                "2 1 0 4\n",
                "2 1 5 4\n",
                "$Nodes",
                "the node block of entity 1 (dimension 2)",
            ),
        ];
        for (from, to, section, item) in cases {
            assert!(base.contains(from), "{from}");
            let (s, i, p) = problem(refused(&base.replacen(from, to, 1)));
            assert_eq!((s.as_str(), i.as_str()), (section, item), "{to}: {p}");
        }
        let unknown = problem(refused(&base.replace("3 1 2 3\n", "3 1 2 99\n")));
        assert_eq!(unknown.2, Problem::UnknownNode(99));
        // A line of a physical curve that leaves the surface.
        let off = problem(refused(&base.replace("\n1 1 2\n", "\n1 1 10\n")));
        assert_eq!(
            off,
            (
                "$Elements".into(),
                "element 1".into(),
                Problem::LineOffMesh(10)
            )
        );
        // A duplicate triangle is refused by Mesh::new; the error adds the Gmsh tags.
        let twice = refused(&base.replace("4 1 4 3\n", "4 1 2 3\n"));
        assert!(matches!(
            &twice,
            GmshError::Mesh { error: MeshError::Duplicate { .. }, gmsh_tags, .. }
                if gmsh_tags == " (Gmsh elements 3 and 4)"
        ));
    }

    #[test]
    fn sections_are_checked_and_unknown_ones_skipped() {
        let base = square_ascii();
        let comment = base.replace(
            "$Entities\n",
            "$Comments\n$Nodes in a comment\n$EndComments\n$Entities\n",
        );
        assert!(parse_msh(comment.as_bytes(), "square.msh").is_ok());
        let unterminated = base.replace("$Entities\n", "$Comments\n");
        assert!(matches!(
            problem(refused(&unterminated)).2,
            Problem::Unterminated(end) if end == "$EndComments"
        ));
        let stray = base.replace("$Entities\n", "hello\n$Entities\n");
        assert_eq!(problem(refused(&stray)).0, "between sections");
        let start = base.find("$Elements").expect("an $Elements section");
        assert_eq!(
            problem(refused(&base[..start])).2,
            Problem::Missing("$Elements")
        );
        let twice = format!("{base}{}", &base[start..]);
        assert_eq!(problem(refused(&twice)).2, Problem::Repeated);
        let partitioned = base.replace(
            "$Entities\n",
            "$PartitionedEntities\n$EndPartitionedEntities\n$Entities\n",
        );
        assert_eq!(problem(refused(&partitioned)).2, Problem::Partitioned);
        assert!(matches!(
            problem(refused("$MeshFormat\n4.1 1 3\n")).2,
            Problem::SizeT(s) if s == "3"
        ));
        assert!(matches!(refused("solid cube\n"), GmshError::Format { .. }));
        let missing = read_msh(Path::new("/nonexistent/floe.msh")).expect_err("no such file");
        assert!(
            missing
                .to_string()
                .starts_with("cannot read /nonexistent/floe.msh")
        );
    }

    /// Deterministic pseudo-random numbers (xorshift64*) for the garbage tests.
    fn xorshift(state: &mut u64) -> u64 {
        *state ^= *state >> 12;
        *state ^= *state << 25;
        *state ^= *state >> 27;
        state.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Every strict prefix of `bytes` that cuts into content is refused (and none panics).
    fn every_truncation_is_refused(bytes: &[u8], step: usize) {
        for cut in (0..bytes.len()).step_by(step) {
            if bytes[cut..].iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            assert!(parse_msh(&bytes[..cut], "cut.msh").is_err(), "cut at {cut}");
        }
    }

    #[test]
    fn truncated_files_and_garbage_give_errors_not_panics() {
        every_truncation_is_refused(square_ascii().as_bytes(), 1);
        every_truncation_is_refused(&write_msh(&square_sections(0.0), Some(true)), 1);
        let mut state = 0x5eed_f10e_u64;
        for length in [0, 1, 7, 64, 1000] {
            let garbage: Vec<u8> = (0..length).map(|_| xorshift(&mut state) as u8).collect();
            assert!(parse_msh(&garbage, "garbage.msh").is_err());
            let mut headed = b"$MeshFormat\n4.1 1 8\n\x01\0\0\0\n$EndMeshFormat\n$Nodes\n".to_vec();
            headed.extend(&garbage);
            assert!(parse_msh(&headed, "garbage.msh").is_err());
        }
        // Flipped bits may leave a valid file (a changed coordinate) or not; either way the
        // reader answers.
        for little in [None, Some(true)] {
            let bytes = write_msh(&square_sections(0.0), little);
            for _ in 0..2000 {
                let mut flipped = bytes.clone();
                let at = xorshift(&mut state) as usize % flipped.len();
                flipped[at] ^= 1 << (xorshift(&mut state) % 8);
                let _ = parse_msh(&flipped, "flipped.msh");
            }
        }
    }

    // The floe of examples/data, made by Gmsh from floe.geo (see the command there).

    fn data(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/data")
            .join(name)
    }

    fn floe(name: &str) -> Mesh {
        read_msh(&data(name)).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The points of floe.geo, by tag: (x, y) in m.
    fn geo_points() -> HashMap<u32, [f64; 2]> {
        let text = std::fs::read_to_string(data("floe.geo")).expect("floe.geo");
        text.lines()
            .filter_map(|l| l.strip_prefix("Point("))
            .map(|l| {
                let (tag, rest) = l.split_once(')').expect("Point(tag)");
                let inside = rest.split_once('{').expect("{").1;
                let v: Vec<f64> = inside
                    .split(',')
                    .take(2)
                    .map(|s| s.trim().parse().expect("a number"))
                    .collect();
                (tag.parse().expect("a tag"), [v[0], v[1]])
            })
            .collect()
    }

    /// Signed area (shoelace) and perimeter of the polygon of the points `tags` of floe.geo.
    fn polygon(tags: &[u32]) -> (f64, f64) {
        let points = geo_points();
        let p: Vec<[f64; 2]> = tags.iter().map(|t| points[t]).collect();
        let (mut area, mut length) = (0.0, 0.0);
        for k in 0..p.len() {
            let (a, b) = (p[k], p[(k + 1) % p.len()]);
            area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
            length += (b[0] - a[0]).hypot(b[1] - a[1]);
        }
        (area, length)
    }

    fn side(a: u32, b: u32) -> f64 {
        let p = geo_points();
        (p[&b][0] - p[&a][0]).hypot(p[&b][1] - p[&a][1])
    }

    #[test]
    fn the_ascii_and_binary_floe_files_give_the_same_mesh() {
        let ascii = floe("floe.msh");
        let binary = floe("floe-binary.msh");
        assert!((1000..=5000).contains(&ascii.triangles().len()));
        assert_eq!(ascii.triangles(), binary.triangles());
        assert_eq!(ascii.patches(), binary.patches());
        // Gmsh writes ASCII coordinates with 16 significant digits (`%.16g`), binary ones
        // exactly: they differ by half a unit of the 16th digit (at most 5e-16 of the value)
        // plus the rounding of the parsed decimal (1.1e-16 of it).
        assert_eq!(ascii.node_count(), binary.node_count());
        for (a, b) in ascii.nodes().iter().zip(binary.nodes()) {
            for axis in 0..2 {
                assert!(
                    (a[axis] - b[axis]).abs() <= 7e-16 * b[axis].abs(),
                    "{a:?} vs {b:?}"
                );
            }
        }
    }

    #[test]
    fn the_floe_patches_are_the_named_physical_curves_with_the_geo_lengths() {
        let mesh = floe("floe.msh");
        let names: Vec<&str> = mesh.patches().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["south", "north", "rest", "hole"]);
        // The sides are straight, so the edges add up to the polygon's sides to round-off.
        let (_, hole) = polygon(&[11, 12, 13, 14, 15]);
        for (name, length) in [
            ("south", side(1, 2)),
            ("north", side(4, 5)),
            ("rest", side(2, 3) + side(3, 4) + side(5, 6) + side(6, 1)),
            ("hole", hole),
        ] {
            let measured = mesh.patch_length(name);
            assert!(
                (measured - length).abs() < 1e-12 * length,
                "{name}: {measured} vs {length}"
            );
        }
    }

    #[test]
    fn the_floe_area_is_the_outline_minus_the_hole_with_two_boundary_loops() {
        let mesh = floe("floe.msh");
        let (outline, _) = polygon(&[1, 2, 3, 4, 5, 6]);
        let (hole, _) = polygon(&[11, 12, 13, 14, 15]);
        let area: f64 = (0..mesh.triangles().len())
            .map(|t| mesh.triangle_area(t))
            .sum();
        // Straight sides: the triangles tile the polygon exactly; the sum of ~3000 areas
        // rounds at about 1e-13 of the total.
        let exact = outline - hole;
        assert!((area - exact).abs() < 1e-11 * exact, "{area} vs {exact}");
        let loops = &mesh.topology().boundary_loops;
        assert_eq!(loops.len(), 2);
        // Every boundary edge is in exactly one patch: the loops hold the patches' edges.
        let edges: usize = mesh.patches().iter().map(|p| p.edges.len()).sum();
        assert_eq!(loops.iter().map(Vec::len).sum::<usize>(), edges);
        let hole_edges = mesh.patch("hole").expect("a hole patch").edges.len();
        assert!(loops.iter().any(|l| l.len() == hole_edges));
    }

    #[test]
    fn truncated_floe_files_are_refused() {
        for name in ["floe.msh", "floe-binary.msh"] {
            let bytes = std::fs::read(data(name)).expect("the floe file");
            every_truncation_is_refused(&bytes, 397);
        }
    }
}
