//! Reading input files with a size limit, so that a wrong path (`/dev/zero`, a huge file)
//! is refused with a message instead of reading until memory runs out.

use std::io::Read;
use std::path::Path;

/// The largest configuration file read, bytes (a configuration is a few kilobytes).
pub const CONFIG_LIMIT: u64 = 16 << 20;

/// The largest data file read (a mesh, a thickness grid, a contact table, a GeoJSON floe,
/// an ensemble record), bytes.
pub const DATA_LIMIT: u64 = 2 << 30;

/// The bytes of the file at `path`, or a message saying why they cannot be read (an I/O
/// error, or a file larger than `limit` bytes).
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, String> {
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > limit {
        return Err(format!(
            "the file is larger than {} MiB, the most floecrack reads from such a file",
            limit >> 20
        ));
    }
    Ok(bytes)
}

/// The text of the file at `path` (UTF-8), or a message saying why it cannot be read.
pub fn read_text(path: &Path, limit: u64) -> Result<String, String> {
    let bytes = read_bytes(path, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        format!("the file is not UTF-8 text (line {line}, byte {at})")
    })
}

/// Reads the Gmsh MSH 4.1 file at `path` (ASCII or binary, at most [`DATA_LIMIT`] bytes) into
/// a mesh ([`crate::mesh::gmsh::parse_msh`]).
pub fn read_msh(path: &Path) -> Result<crate::mesh::Mesh, crate::mesh::gmsh::GmshError> {
    let file = path.display().to_string();
    let bytes =
        read_bytes(path, DATA_LIMIT).map_err(|message| crate::mesh::gmsh::GmshError::Read {
            file: file.clone(),
            message,
        })?;
    crate::mesh::gmsh::parse_msh(&bytes, &file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endless_and_binary_files_are_refused() {
        let e = read_bytes(Path::new("/dev/zero"), 1 << 10).unwrap_err();
        assert!(e.contains("larger than"), "{e}");
        let dir = std::env::temp_dir().join(format!("floecrack-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.toml");
        std::fs::write(&path, b"a = 1\nb = \xff\n").unwrap();
        let e = read_text(&path, CONFIG_LIMIT).unwrap_err();
        assert!(e.contains("line 2"), "{e}");
        std::fs::write(&path, "a = 1\n").unwrap();
        assert_eq!(read_text(&path, CONFIG_LIMIT).unwrap(), "a = 1\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_mesh_file_is_named() {
        let missing = read_msh(Path::new("/nonexistent/floe.msh")).expect_err("no such file");
        let text = missing.to_string();
        assert!(
            text.starts_with("cannot read /nonexistent/floe.msh"),
            "{text}"
        );
    }
}
