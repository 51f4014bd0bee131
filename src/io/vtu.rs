//! A writer of VTK XML unstructured grids of triangles (`.vtu`, the format ParaView opens),
//! independent of the solver: points, triangles and named point and cell arrays in, the
//! file's bytes out.
//!
//! The file is one XML document (VTK's "XML file formats", version 1.0):
//!
//! ```text
//! <VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
//!   <UnstructuredGrid>
//!     <Piece NumberOfPoints="N" NumberOfCells="M">
//!       <PointData Scalars="…" Vectors="…"> one DataArray per point array </PointData>
//!       <CellData Scalars="…" Vectors="…"> one DataArray per cell array </CellData>
//!       <Points> Float64, 3 components: x, y, z = 0 </Points>
//!       <Cells> connectivity (Int64, 3 point indices per triangle, counter-clockwise as
//!               given), offsets (Int64: 3, 6, 9, …, the end of each cell's indices),
//!               types (UInt8: 5, VTK_TRIANGLE) </Cells>
//!     </Piece>
//!   </UnstructuredGrid>
//! </VTKFile>
//! ```
//!
//! Every `DataArray` has `format="binary"`: its text is the standard base64 (RFC 4648, with
//! padding) of one block, an 8-byte little-endian unsigned header holding the byte count of
//! the values, followed by the values in little-endian order (scalars one per point or
//! cell, 3-vectors as consecutive triples). Base64 keeps the document valid XML at 4/3 of
//! the binary size, and the values are bit-exact, where decimal text would need 17
//! significant digits per number to round-trip. The first scalar and the first vector array
//! of each section are named as its active attributes (`Scalars`, `Vectors`), which ParaView
//! uses on opening.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use std::fmt::Write;

/// The values of one array, one entry per point or per cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Values<'a> {
    /// One number per entry.
    Scalars(&'a [f64]),
    /// Three components per entry.
    Vectors(&'a [[f64; 3]]),
}

impl Values<'_> {
    fn len(&self) -> usize {
        match self {
            Values::Scalars(v) => v.len(),
            Values::Vectors(v) => v.len(),
        }
    }
}

/// A named array of point or cell data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DataArray<'a> {
    /// The name ParaView lists (any text but empty; XML special characters are escaped).
    pub name: &'a str,
    /// The values.
    pub values: Values<'a>,
}

impl<'a> DataArray<'a> {
    /// A scalar array.
    pub fn scalars(name: &'a str, values: &'a [f64]) -> DataArray<'a> {
        DataArray {
            name,
            values: Values::Scalars(values),
        }
    }

    /// A 3-vector array.
    pub fn vectors(name: &'a str, values: &'a [[f64; 3]]) -> DataArray<'a> {
        DataArray {
            name,
            values: Values::Vectors(values),
        }
    }
}

/// Whether an array belongs to the points or to the cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// Point data: one entry per point.
    Point,
    /// Cell data: one entry per triangle.
    Cell,
}

impl Location {
    fn word(self) -> &'static str {
        match self {
            Location::Point => "point",
            Location::Cell => "cell",
        }
    }
}

/// A grid that cannot be written: the caller's arrays do not fit together.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VtuError {
    /// An array's length is not the number of points (or cells).
    #[error("{} array `{name}` has {found} entries for {expected} {}s", .location.word(), .location.word())]
    Length {
        location: Location,
        name: String,
        found: usize,
        expected: usize,
    },
    /// A triangle names a point that does not exist.
    #[error("triangle {triangle} refers to point {point} of {points}")]
    PointIndex {
        triangle: usize,
        point: usize,
        points: usize,
    },
    /// An array has an empty name, or the name of an earlier array of the same section.
    #[error("{} array name `{name}` is empty or used twice", .location.word())]
    Name { location: Location, name: String },
}

/// The `.vtu` file of the triangles `triangles` (indices into `points`) with `point_data`
/// (one entry per point) and `cell_data` (one entry per triangle), in the order given.
pub fn triangle_grid(
    points: &[[f64; 2]],
    triangles: &[[usize; 3]],
    point_data: &[DataArray],
    cell_data: &[DataArray],
) -> Result<Vec<u8>, VtuError> {
    check(Location::Point, point_data, points.len())?;
    check(Location::Cell, cell_data, triangles.len())?;
    for (triangle, nodes) in triangles.iter().enumerate() {
        if let Some(&point) = nodes.iter().find(|&&n| n >= points.len()) {
            return Err(VtuError::PointIndex {
                triangle,
                point,
                points: points.len(),
            });
        }
    }

    let mut xml = String::from(concat!(
        "<?xml version=\"1.0\"?>\n",
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" ",
        "header_type=\"UInt64\">\n",
        "  <UnstructuredGrid>\n"
    ));
    // Writing to a String cannot fail.
    let _ = writeln!(
        xml,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        points.len(),
        triangles.len()
    );
    data_section(&mut xml, "PointData", point_data);
    data_section(&mut xml, "CellData", cell_data);

    xml.push_str("      <Points>\n");
    let coordinates = block(
        points
            .iter()
            .flat_map(|p| [p[0], p[1], 0.0])
            .map(f64::to_le_bytes),
    );
    data_array(&mut xml, "Float64", None, 3, &coordinates);
    xml.push_str("      </Points>\n      <Cells>\n");
    // Indices below `points.len()` and offsets up to 3 × `triangles.len()` fit an i64: a
    // slice never holds more than isize::MAX elements.
    let connectivity = block(
        triangles
            .iter()
            .flatten()
            .map(|&n| (n as i64).to_le_bytes()),
    );
    data_array(&mut xml, "Int64", Some("connectivity"), 1, &connectivity);
    let offsets = block((1..=triangles.len()).map(|k| (3 * k as i64).to_le_bytes()));
    data_array(&mut xml, "Int64", Some("offsets"), 1, &offsets);
    let types = block(triangles.iter().map(|_| [VTK_TRIANGLE]));
    data_array(&mut xml, "UInt8", Some("types"), 1, &types);
    xml.push_str(concat!(
        "      </Cells>\n",
        "    </Piece>\n",
        "  </UnstructuredGrid>\n",
        "</VTKFile>\n"
    ));
    Ok(xml.into_bytes())
}

/// VTK's cell type number of a linear triangle.
const VTK_TRIANGLE: u8 = 5;

fn check(location: Location, arrays: &[DataArray], expected: usize) -> Result<(), VtuError> {
    for (k, a) in arrays.iter().enumerate() {
        if a.name.is_empty() || arrays[..k].iter().any(|b| b.name == a.name) {
            return Err(VtuError::Name {
                location,
                name: a.name.to_string(),
            });
        }
        if a.values.len() != expected {
            return Err(VtuError::Length {
                location,
                name: a.name.to_string(),
                found: a.values.len(),
                expected,
            });
        }
    }
    Ok(())
}

/// `<PointData>` or `<CellData>` with its arrays.
fn data_section(xml: &mut String, tag: &str, arrays: &[DataArray]) {
    let _ = write!(xml, "      <{tag}");
    let first_scalar = arrays
        .iter()
        .find(|a| matches!(a.values, Values::Scalars(_)));
    let first_vector = arrays
        .iter()
        .find(|a| matches!(a.values, Values::Vectors(_)));
    for (attribute, array) in [("Scalars", first_scalar), ("Vectors", first_vector)] {
        if let Some(a) = array {
            let _ = write!(xml, " {attribute}=\"{}\"", escape(a.name));
        }
    }
    xml.push_str(">\n");
    for a in arrays {
        match a.values {
            Values::Scalars(v) => {
                let bytes = block(v.iter().map(|x| x.to_le_bytes()));
                data_array(xml, "Float64", Some(a.name), 1, &bytes);
            }
            Values::Vectors(v) => {
                let bytes = block(v.iter().flatten().map(|x| x.to_le_bytes()));
                data_array(xml, "Float64", Some(a.name), 3, &bytes);
            }
        }
    }
    let _ = writeln!(xml, "      </{tag}>");
}

/// The binary block of `values`: the UInt64 byte count, then the values' bytes.
fn block<const WIDTH: usize>(values: impl Iterator<Item = [u8; WIDTH]>) -> Vec<u8> {
    let mut block = vec![0; 8];
    for v in values {
        block.extend_from_slice(&v);
    }
    let bytes = (block.len() - 8) as u64;
    block[..8].copy_from_slice(&bytes.to_le_bytes());
    block
}

/// One `DataArray` element holding `block` in base64.
fn data_array(
    xml: &mut String,
    type_name: &str,
    name: Option<&str>,
    components: usize,
    block: &[u8],
) {
    let _ = write!(xml, "        <DataArray type=\"{type_name}\"");
    if let Some(name) = name {
        let _ = write!(xml, " Name=\"{}\"", escape(name));
    }
    let _ = write!(
        xml,
        " NumberOfComponents=\"{components}\" format=\"binary\">"
    );
    STANDARD.encode_string(block, xml);
    xml.push_str("</DataArray>\n");
}

/// `text` as an XML attribute value between double quotes.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit square split along its diagonal.
    const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    const HALVES: [[usize; 3]; 2] = [[0, 1, 2], [0, 2, 3]];

    fn text(bytes: &[u8]) -> &str {
        std::str::from_utf8(bytes).expect("UTF-8")
    }

    /// The array named `name` (or the unnamed points array for `None`): its attributes'
    /// type and component count, and its decoded block after checking the header.
    fn decoded(xml: &str, name: Option<&str>) -> (String, usize, Vec<u8>) {
        let doc = roxmltree::Document::parse(xml).expect("well-formed XML");
        let node = doc
            .descendants()
            .find(|n| n.has_tag_name("DataArray") && n.attribute("Name") == name)
            .unwrap_or_else(|| panic!("no array {name:?}"));
        assert_eq!(node.attribute("format"), Some("binary"));
        let block = STANDARD.decode(node.text().unwrap_or("")).expect("base64");
        let header = u64::from_le_bytes(block[..8].try_into().expect("8 bytes"));
        assert_eq!(header as usize, block.len() - 8, "{name:?}");
        let components = node
            .attribute("NumberOfComponents")
            .expect("component count")
            .parse()
            .expect("a number");
        (
            node.attribute("type").expect("type").to_string(),
            components,
            block[8..].to_vec(),
        )
    }

    fn floats(bytes: &[u8]) -> Vec<f64> {
        bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect()
    }

    fn integers(bytes: &[u8]) -> Vec<i64> {
        bytes
            .chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect()
    }

    #[test]
    fn square_writes_its_points_cells_and_arrays_bit_for_bit() {
        let s = [1.0, -0.25, 1e-300, f64::MAX];
        let u = [
            [0.5, -0.5, 0.0],
            [1.0, 2.0, 0.0],
            [0.0; 3],
            [-1e-3, 7.0, 0.0],
        ];
        let psi = [3.5, f64::MIN_POSITIVE];
        let bytes = triangle_grid(
            &SQUARE,
            &HALVES,
            &[DataArray::vectors("u", &u), DataArray::scalars("s", &s)],
            &[DataArray::scalars("psi", &psi)],
        )
        .expect("consistent arrays");
        let xml = text(&bytes);
        let doc = roxmltree::Document::parse(xml).expect("well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.attribute("type"), Some("UnstructuredGrid"));
        assert_eq!(root.attribute("byte_order"), Some("LittleEndian"));
        assert_eq!(root.attribute("header_type"), Some("UInt64"));
        let piece = doc
            .descendants()
            .find(|n| n.has_tag_name("Piece"))
            .expect("a piece");
        assert_eq!(piece.attribute("NumberOfPoints"), Some("4"));
        assert_eq!(piece.attribute("NumberOfCells"), Some("2"));
        let point_data = piece
            .children()
            .find(|n| n.has_tag_name("PointData"))
            .expect("point data");
        assert_eq!(point_data.attribute("Scalars"), Some("s"));
        assert_eq!(point_data.attribute("Vectors"), Some("u"));

        let (kind, components, points) = decoded(xml, None);
        assert_eq!((kind.as_str(), components), ("Float64", 3));
        let flat: Vec<f64> = SQUARE.iter().flat_map(|p| [p[0], p[1], 0.0]).collect();
        assert_eq!(floats(&points), flat);
        let (kind, components, values) = decoded(xml, Some("u"));
        assert_eq!((kind.as_str(), components), ("Float64", 3));
        assert_eq!(floats(&values), u.concat());
        let (_, components, values) = decoded(xml, Some("s"));
        assert_eq!(components, 1);
        assert_eq!(floats(&values), s);
        assert_eq!(floats(&decoded(xml, Some("psi")).2), psi);

        let (kind, _, connectivity) = decoded(xml, Some("connectivity"));
        assert_eq!(kind, "Int64");
        assert_eq!(integers(&connectivity), [0, 1, 2, 0, 2, 3]);
        let (kind, _, offsets) = decoded(xml, Some("offsets"));
        assert_eq!(kind, "Int64");
        assert_eq!(integers(&offsets), [3, 6]);
        let (kind, _, types) = decoded(xml, Some("types"));
        assert_eq!(kind, "UInt8");
        assert_eq!(types, [5, 5]);
    }

    #[test]
    fn blocks_are_the_byte_count_then_the_values_in_standard_base64() {
        // Worked by hand: the count 2 as 8 little-endian bytes, then 05 05, is the 10 bytes
        // 02 00 00 00 00 00 00 00 05 05, in base64 "AgAAAAAAAAAFBQ==" (two padding signs
        // for the 2 bytes over a multiple of 3); the offsets 3, 6 after the count 16 are
        // "EAAAAAAAAAADAAAAAAAAAAYAAAAAAAAA".
        let bytes = triangle_grid(&SQUARE, &HALVES, &[], &[]).expect("a bare grid");
        let xml = text(&bytes);
        assert!(
            xml.contains("Name=\"types\" NumberOfComponents=\"1\" format=\"binary\">AgAAAAAAAAAFBQ==</DataArray>"),
            "{xml}"
        );
        assert!(xml.contains(">EAAAAAAAAAADAAAAAAAAAAYAAAAAAAAA</DataArray>"));
    }

    #[test]
    fn arrays_of_the_wrong_length_and_stray_indices_are_refused() {
        let three = [1.0; 3];
        let two = [1.0; 2];
        assert_eq!(
            triangle_grid(&SQUARE, &HALVES, &[DataArray::scalars("s", &three)], &[]),
            Err(VtuError::Length {
                location: Location::Point,
                name: "s".into(),
                found: 3,
                expected: 4
            })
        );
        let err =
            triangle_grid(&SQUARE, &HALVES, &[], &[DataArray::scalars("psi", &three)]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "cell array `psi` has 3 entries for 2 cells"
        );
        let u = [[0.0; 3]; 2];
        assert!(matches!(
            triangle_grid(&SQUARE, &HALVES, &[DataArray::vectors("u", &u)], &[]),
            Err(VtuError::Length { found: 2, .. })
        ));
        assert_eq!(
            triangle_grid(&SQUARE, &[[0, 1, 2], [0, 2, 4]], &[], &[]),
            Err(VtuError::PointIndex {
                triangle: 1,
                point: 4,
                points: 4
            })
        );
        for names in [["", "b"], ["a", "a"]] {
            let arrays = names.map(|n| DataArray::scalars(n, &two));
            assert!(matches!(
                triangle_grid(&SQUARE, &HALVES, &[], &arrays),
                Err(VtuError::Name {
                    location: Location::Cell,
                    ..
                })
            ));
        }
    }

    #[test]
    fn names_with_xml_characters_and_empty_grids_stay_valid_xml() {
        let s = [0.0; 4];
        let name = "a<b & \"c\">";
        let bytes =
            triangle_grid(&SQUARE, &HALVES, &[DataArray::scalars(name, &s)], &[]).expect("valid");
        assert_eq!(floats(&decoded(text(&bytes), Some(name)).2), s);

        let bytes = triangle_grid(&[], &[], &[], &[]).expect("an empty grid");
        let xml = text(&bytes);
        assert!(xml.contains("NumberOfPoints=\"0\" NumberOfCells=\"0\""));
        assert!(decoded(xml, Some("connectivity")).2.is_empty());
        assert_eq!(escape("a&\"<>"), "a&amp;&quot;&lt;&gt;");
    }
}
