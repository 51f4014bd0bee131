//! A reader of the VTU files floecrack writes, independent of its writer: roxmltree parses the
//! XML and each binary `DataArray` is decoded here (base64, then the UInt64 byte count, then
//! little-endian values), as VTK's XML format defines it. Reading checks the structure every
//! file must have: an unstructured grid of triangles whose connectivity indexes its points,
//! offsets 3, 6, 9, …, every array as long as the points (or cells) times its components.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use std::path::Path;

/// A named point or cell array.
pub struct Array {
    pub name: String,
    pub components: usize,
    /// `components` numbers per point (or cell), one after the other.
    pub values: Vec<f64>,
}

/// What a VTU file holds.
pub struct Vtu {
    pub points: usize,
    pub cells: usize,
    pub point_data: Vec<Array>,
    pub cell_data: Vec<Array>,
}

impl Vtu {
    /// The point array `name`.
    pub fn point(&self, name: &str) -> &Array {
        self.point_data
            .iter()
            .find(|a| a.name == name)
            .unwrap_or_else(|| panic!("no point array {name}"))
    }

    /// The names and component counts of the point arrays, in order.
    pub fn point_layout(&self) -> Vec<(&str, usize)> {
        layout(&self.point_data)
    }

    /// The names and component counts of the cell arrays, in order.
    pub fn cell_layout(&self) -> Vec<(&str, usize)> {
        layout(&self.cell_data)
    }
}

fn layout(arrays: &[Array]) -> Vec<(&str, usize)> {
    arrays
        .iter()
        .map(|a| (a.name.as_str(), a.components))
        .collect()
}

/// The point arrays of every floecrack field file: u (a 3-vector), s, h.
pub const POINT_FIELDS: [(&str, usize); 3] = [("u", 3), ("s", 1), ("h", 1)];
/// The cell arrays of every floecrack field file: Ψ and the three stress components.
pub const CELL_FIELDS: [(&str, usize); 4] = [
    ("psi", 1),
    ("stress_xx", 1),
    ("stress_yy", 1),
    ("stress_xy", 1),
];

/// The decoded block of a binary DataArray, after checking its byte-count header.
fn block(node: roxmltree::Node) -> Vec<u8> {
    assert_eq!(node.attribute("format"), Some("binary"));
    let bytes = STANDARD
        .decode(node.text().unwrap_or("").trim())
        .expect("base64");
    let (header, values) = bytes.split_at(8);
    let count = u64::from_le_bytes(header.try_into().expect("an 8-byte header"));
    assert_eq!(count as usize, values.len(), "the header counts the bytes");
    values.to_vec()
}

/// The first child of `parent` with the tag `tag`.
fn child<'a, 'input>(
    parent: roxmltree::Node<'a, 'input>,
    tag: &str,
) -> roxmltree::Node<'a, 'input> {
    parent
        .children()
        .find(|n| n.has_tag_name(tag))
        .unwrap_or_else(|| panic!("no {tag}"))
}

fn components(node: roxmltree::Node) -> usize {
    node.attribute("NumberOfComponents")
        .unwrap_or("1")
        .parse()
        .expect("a component count")
}

fn words(bytes: &[u8]) -> impl Iterator<Item = [u8; 8]> + '_ {
    bytes
        .chunks_exact(8)
        .map(|c| c.try_into().expect("8 bytes"))
}

/// The Float64 arrays of a `PointData` or `CellData` section, each `entries` long.
fn arrays(section: roxmltree::Node, entries: usize) -> Vec<Array> {
    section
        .children()
        .filter(|n| n.has_tag_name("DataArray"))
        .map(|n| {
            assert_eq!(n.attribute("type"), Some("Float64"));
            let values: Vec<f64> = words(&block(n)).map(f64::from_le_bytes).collect();
            let components = components(n);
            let name = n.attribute("Name").expect("a name").to_string();
            assert_eq!(values.len(), entries * components, "{name}");
            Array {
                name,
                components,
                values,
            }
        })
        .collect()
}

/// Reads `path`, checking its structure.
pub fn read(path: &Path) -> Vtu {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.attribute("type"), Some("UnstructuredGrid"));
    assert_eq!(root.attribute("byte_order"), Some("LittleEndian"));
    assert_eq!(root.attribute("header_type"), Some("UInt64"));
    let pieces: Vec<_> = root
        .descendants()
        .filter(|n| n.has_tag_name("Piece"))
        .collect();
    assert_eq!(pieces.len(), 1);
    let piece = pieces[0];
    let count = |attribute| -> usize {
        piece
            .attribute(attribute)
            .expect("a count")
            .parse()
            .expect("a number")
    };
    let (points, cells) = (count("NumberOfPoints"), count("NumberOfCells"));
    let cell_array = |name: &str| {
        child(piece, "Cells")
            .children()
            .find(|n| n.attribute("Name") == Some(name))
            .unwrap_or_else(|| panic!("no cell array {name}"))
    };

    let coordinates = child(child(piece, "Points"), "DataArray");
    assert_eq!(coordinates.attribute("type"), Some("Float64"));
    assert_eq!(components(coordinates), 3);
    let xyz: Vec<f64> = words(&block(coordinates)).map(f64::from_le_bytes).collect();
    assert_eq!(xyz.len(), 3 * points);
    assert!(xyz.chunks_exact(3).all(|p| p[2] == 0.0), "a plane floe");

    let integers = |name: &str| -> Vec<i64> {
        let node = cell_array(name);
        assert_eq!(node.attribute("type"), Some("Int64"), "{name}");
        words(&block(node)).map(i64::from_le_bytes).collect()
    };
    let connectivity = integers("connectivity");
    assert_eq!(connectivity.len(), 3 * cells);
    assert!(
        connectivity
            .iter()
            .all(|&n| 0 <= n && (n as usize) < points)
    );
    let offsets = integers("offsets");
    assert!(offsets.iter().zip(1..).all(|(&o, k)| o == 3 * k));
    assert_eq!(offsets.len(), cells);
    let types = cell_array("types");
    assert_eq!(types.attribute("type"), Some("UInt8"));
    let types = block(types);
    assert!(
        types.len() == cells && types.iter().all(|&t| t == 5),
        "triangles"
    );

    Vtu {
        points,
        cells,
        point_data: arrays(child(piece, "PointData"), points),
        cell_data: arrays(child(piece, "CellData"), cells),
    }
}
