//! An MSH file's sections in order: the `$MeshFormat` header, then each section by its name
//! (`$Nodes` and `$Elements` here, the physical groups in `physical.rs`, others skipped), into
//! the parts of the file a 2D mesh needs ([`File`]).

use super::Problem;
use super::records::{Cursor, Encoding, Fault, Record, fault, shown};
use std::collections::HashMap;

/// The parts of an MSH file a 2D mesh needs, in Gmsh's tags.
#[derive(Default)]
pub(super) struct File {
    /// Name of each physical group, by (dimension, physical tag).
    pub(super) physical_names: HashMap<(i32, i32), String>,
    /// Physical tags of each curve entity.
    pub(super) curve_groups: HashMap<i32, Vec<i32>>,
    /// (node tag, coordinates) in the order of `$Nodes`.
    pub(super) nodes: Vec<(u64, [f64; 3])>,
    /// Position in `nodes` of each node tag.
    pub(super) node_index: HashMap<u64, usize>,
    /// (element tag, node tags) of each 3-node triangle.
    pub(super) triangles: Vec<(u64, [u64; 3])>,
    /// (element tag, curve entity tag, node tags) of each 2-node line.
    pub(super) lines: Vec<(u64, i32, [u64; 2])>,
}

impl File {
    pub(super) fn parse(bytes: &[u8]) -> Result<File, Fault> {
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
