//! The layering rule of the README's design section: the numerics take data, not the
//! configuration. No module from `geometry` to `protocols` may use the configuration, TOML, the
//! plotting, command-line or thread-pool crates.

use std::path::{Path, PathBuf};

/// The numeric modules, as files or folders under `src/`.
const NUMERICS: [&str; 12] = [
    "geometry.rs",
    "grid.rs",
    "mesh",
    "thickness.rs",
    "material.rs",
    "problem.rs",
    "fem",
    "linalg.rs",
    "solver",
    "post",
    "protocols.rs",
    "vtu.rs",
];

const FORBIDDEN: [&str; 6] = [
    "crate::io::config",
    "crate::study::experiment",
    "toml::",
    "plotters",
    "rayon",
    "clap",
];

fn rust_files(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_dir() {
        for entry in std::fs::read_dir(path).expect("a readable source folder") {
            rust_files(&entry.expect("a directory entry").path(), out);
        }
    } else if path.extension().is_some_and(|e| e == "rs") {
        out.push(path.to_path_buf());
    }
}

#[test]
fn the_numerics_do_not_use_the_configuration_or_the_front_end_crates() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    for module in NUMERICS {
        let path = src.join(module);
        assert!(path.exists(), "{} is missing", path.display());
        rust_files(&path, &mut files);
    }
    assert!(files.len() >= NUMERICS.len());
    let mut offences = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("a readable source file");
        for (k, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for word in FORBIDDEN {
                if code.contains(word) {
                    offences.push(format!("{}:{}: {word}", file.display(), k + 1));
                }
            }
        }
    }
    assert!(offences.is_empty(), "{}", offences.join("\n"));
}
