//! The layering rule of docs/guide/library.md and the architecture: the crate's folders are
//! levels, and a module uses only its own level and those below. The numerics take data, not
//! the configuration: nothing from `geometry` to `protocols` uses `io`, `plot`, `study`, TOML,
//! the plotting, command-line or thread-pool crates.

use std::path::{Path, PathBuf};

/// The levels, lowest first: each module of `src/` (a file or a folder) and its level.
const LEVELS: [(&str, usize); 12] = [
    ("geometry", 0),
    ("mesh", 1),
    ("physics", 2),
    ("problem", 3),
    ("linalg", 4),
    ("fem", 5),
    ("post", 6),
    ("solver", 7),
    ("protocols", 8),
    ("io", 9),
    ("plot", 10),
    ("study", 11),
];

/// The highest numeric level: below it no module reads input or draws.
const NUMERICS_TOP: usize = 8;

/// External crates and the lowest level allowed to use each.
const CRATES: [(&str, usize); 4] = [("toml", 9), ("plotters", 10), ("rayon", 11), ("clap", 12)];

/// Files of `src/` that are not a level's: the crate root and the command line.
const OUTSIDE: [&str; 3] = ["lib.rs", "main.rs", "commands"];

fn rust_files(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_dir() {
        for entry in std::fs::read_dir(path).expect("a readable source folder") {
            rust_files(&entry.expect("a directory entry").path(), out);
        }
    } else if path.extension().is_some_and(|e| e == "rs") {
        out.push(path.to_path_buf());
    }
}

/// The level of the module a path `src/<module>[.rs | /...]` belongs to.
fn level_of(module: &str) -> Option<usize> {
    LEVELS.iter().find(|(m, _)| *m == module).map(|&(_, l)| l)
}

/// Every `crate::<module>` and external crate a line of code names (comments dropped).
fn names(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().last();
        let after = &rest[i + "crate::".len()..];
        let word: String = after
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // `floecrack::...` and `$crate::` are not this crate's paths.
        if !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') && !word.is_empty()
        {
            found.push(format!("crate::{word}"));
        }
        rest = after;
    }
    for (name, _) in CRATES {
        let token = format!("{name}::");
        let mut rest = code;
        while let Some(i) = rest.find(&token) {
            let before = rest[..i].chars().last();
            if !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                found.push(name.to_string());
            }
            rest = &rest[i + token.len()..];
        }
    }
    found
}

/// The offences of one file of module `module` (at `level`): each a line naming what it uses.
fn offences(file: &Path, module: &str, level: usize) -> Vec<String> {
    let text = std::fs::read_to_string(file).expect("a readable source file");
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        for name in names(code) {
            let (used, allowed) = match name.strip_prefix("crate::") {
                Some(m) => match level_of(m) {
                    Some(l) => (l, l <= level),
                    None => continue,
                },
                None => {
                    let lowest = CRATES.iter().find(|(c, _)| *c == name).map(|&(_, l)| l);
                    let lowest = lowest.expect("a listed crate");
                    (lowest, level >= lowest)
                }
            };
            let numerics_rule = level <= NUMERICS_TOP && used > NUMERICS_TOP;
            if !allowed || numerics_rule {
                out.push(format!(
                    "{}:{}: `{module}` (level {level}) uses `{name}` (level {used})",
                    file.display(),
                    k + 1
                ));
            }
        }
    }
    out
}

/// The offences of the whole of `src/`, and the number of files checked.
fn check(src: &Path) -> (Vec<String>, usize) {
    let mut all = Vec::new();
    let mut checked = 0;
    for entry in std::fs::read_dir(src).expect("src/") {
        let path = entry.expect("an entry").path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let module = name.strip_suffix(".rs").unwrap_or(name).to_string();
        if OUTSIDE.contains(&name) {
            continue;
        }
        let Some(level) = level_of(&module) else {
            all.push(format!(
                "{} belongs to no level: add it to LEVELS (and to lib.rs's list)",
                path.display()
            ));
            continue;
        };
        let mut files = Vec::new();
        rust_files(&path, &mut files);
        for file in &files {
            all.extend(offences(file, &module, level));
        }
        checked += files.len();
    }
    (all, checked)
}

#[test]
fn every_module_uses_only_its_own_level_and_those_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let (offences, checked) = check(&src);
    assert!(checked > 40, "only {checked} files checked");
    assert!(offences.is_empty(), "{}", offences.join("\n"));
}

#[test]
fn a_numeric_module_that_reads_the_configuration_is_caught() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let solver = dir.path().join("solver");
    std::fs::create_dir(&solver).expect("a folder");
    std::fs::write(
        solver.join("mod.rs"),
        "use crate::mesh::Mesh;\nuse crate::io::config::Config; // the offence\n",
    )
    .expect("a file");
    std::fs::write(
        dir.path().join("geometry.rs"),
        "fn f() { let _ = toml::Table::new(); }\n",
    )
    .expect("a file");
    std::fs::write(dir.path().join("stray.rs"), "").expect("a file");
    let (offences, _) = check(dir.path());
    assert_eq!(offences.len(), 3, "{offences:#?}");
    assert!(offences[..].iter().any(|o| o.contains("uses `crate::io`")));
    assert!(offences.iter().any(|o| o.contains("uses `toml`")));
    assert!(
        offences
            .iter()
            .any(|o| o.contains("stray.rs belongs to no level"))
    );
}
