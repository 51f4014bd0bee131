//! The documents against the code: the configuration reference
//! (`docs/reference/configuration.md`) names every configuration key and no other, and every
//! relative link in README.md and docs/ points at a file (and heading) that exists.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

use floecrack::io::config::Config;

/// A field name no configuration struct has: deserialising it makes serde list the fields
/// the struct does have (`deny_unknown_fields`).
const PROBE: &str = "__reference_probe__";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One step of a key's path: a field, and whether it holds an array of tables.
type Step = (String, bool);

/// The fields of the table at `path`, as serde's derive lists them in its error for an
/// unknown field; `None` when no table (or array of tables) of a struct lives there.
fn fields_at(path: &[Step]) -> Option<Vec<String>> {
    let mut probe = toml::Table::new();
    probe.insert(PROBE.to_string(), toml::Value::Integer(1));
    let mut value = toml::Value::Table(probe);
    for (name, is_array) in path.iter().rev() {
        if *is_array {
            value = toml::Value::Array(vec![value]);
        }
        let mut table = toml::Table::new();
        table.insert(name.clone(), value);
        value = toml::Value::Table(table);
    }
    let message = match value.try_into::<Config>() {
        Ok(_) => panic!("a configuration with the field {PROBE} was accepted"),
        Err(e) => e.to_string(),
    };
    let marker = format!("unknown field `{PROBE}`");
    let (_, rest) = message.split_once(&marker)?;
    let expected = rest.lines().next().unwrap_or("");
    let names: Vec<String> = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect();
    Some(names)
}

/// Every leaf key of the configuration in dotted form (`mesh.nx`, `floe.patches.name`,
/// `loads.contact.file`), found by walking the structs through serde: a field is a table
/// when a probe inside it is reported as an unknown field of another struct, an array of
/// tables when a probe in its first element is, and a leaf otherwise. This covers every
/// field, including the optional ones that the serialised form leaves out when unset.
fn config_keys() -> BTreeSet<String> {
    fn walk(path: &mut Vec<Step>, keys: &mut BTreeSet<String>) {
        let fields = fields_at(path).expect("the probe reaches a struct");
        for field in fields {
            let mut found = false;
            for is_array in [false, true] {
                path.push((field.clone(), is_array));
                if fields_at(path).is_some() {
                    walk(path, keys);
                    found = true;
                }
                path.pop();
                if found {
                    break;
                }
            }
            if !found {
                let mut dotted: Vec<&str> = path.iter().map(|(n, _)| n.as_str()).collect();
                dotted.push(&field);
                keys.insert(dotted.join("."));
            }
        }
    }
    let mut keys = BTreeSet::new();
    walk(&mut Vec::new(), &mut keys);
    keys
}

/// The leaf keys of a TOML table in dotted form; arrays of tables contribute the keys of
/// their elements under the array's name, and empty arrays nothing (an empty array of
/// tables cannot be told from an empty array of values).
fn toml_keys(prefix: &str, table: &toml::Table, keys: &mut BTreeSet<String>) {
    for (name, value) in table {
        let dotted = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        match value {
            toml::Value::Array(items) if items.is_empty() => {}
            toml::Value::Table(t) => toml_keys(&dotted, t, keys),
            toml::Value::Array(items)
                if !items.is_empty() && items.iter().all(toml::Value::is_table) =>
            {
                for item in items {
                    toml_keys(&dotted, item.as_table().unwrap(), keys);
                }
            }
            _ => {
                keys.insert(dotted);
            }
        }
    }
}

/// A configuration in which every optional key is set, and every array of tables has an
/// entry with all its keys. A key the serialised form leaves out while unset must be given
/// here; the test below says which when one is missing.
const EVERY_KEY_SET: &str = r#"
[floe]
outline = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
holes = [[[0.1, 0.1], [0.2, 0.1], [0.1, 0.2]]]
file = "floe.geojson"
[[floe.patches]]
name = "north"
edges = [2, 3]

[mesh]
fine_cell_size = 2.5
file = "floe.msh"

[thickness]
center = [500.0, 500.0]
length = 1000.0
height_range = [0.0, 1.0]
file = "thickness.csv"
[[thickness.segments]]
a = [0.0, 0.0]
b = [1.0, 1.0]
height = 0.2

[loading]
displacement = 5e-3
tolerance = 1e-6

[fracture]
min_fragment_area = 100.0

[[loads]]
kind = "force"
patch = "north"
traction = [0.0, 1.0]
pressure = 1.0
ux = 0.0
uy = 0.0
scaled = true
at = [0.0, 0.0]
force = [0.0, 1.0]
width = 10.0
file = "contacts.csv"
[loads.contact]
file = "contacts.csv"
line = 2
other_id = 7.0
torque = 0.0
overlap = 0.0
"#;

/// The keys the reference documents: the first cell of every table row that is one
/// backticked dotted name (the convention stated at the top of the reference).
fn documented_keys(text: &str) -> Vec<String> {
    let mut keys = Vec::new();
    for line in text.lines() {
        let Some(row) = line.trim().strip_prefix('|') else {
            continue;
        };
        let cell = row.split('|').next().unwrap_or("").trim();
        let Some(name) = cell.strip_prefix('`').and_then(|c| c.strip_suffix('`')) else {
            continue;
        };
        let is_key = name.contains('.')
            && name.split('.').all(|part| {
                !part.is_empty() && part.chars().all(|c| c.is_ascii_lowercase() || c == '_')
            });
        if is_key {
            keys.push(name.to_string());
        }
    }
    keys
}

#[test]
fn the_walk_finds_what_the_serialised_configuration_holds() {
    let keys = config_keys();
    // Sanity: the walk reaches plain keys, arrays of tables and tables inside them.
    for key in [
        "mesh.nx",
        "floe.patches.name",
        "thickness.segments.a",
        "loads.contact.file",
    ] {
        assert!(keys.contains(key), "the walk missed {key}: {keys:?}");
    }
    let mut defaults = BTreeSet::new();
    let paper: toml::Table = toml::from_str(&Config::paper().to_toml()).unwrap();
    toml_keys("", &paper, &mut defaults);
    let unknown: Vec<_> = defaults.difference(&keys).collect();
    assert!(
        unknown.is_empty(),
        "serialised but not found by the walk: {unknown:?}"
    );

    // Every key, optional ones included, survives a round trip through the serialised form.
    let full: Config = toml::from_str(EVERY_KEY_SET).expect("EVERY_KEY_SET is a configuration");
    let mut serialised = BTreeSet::new();
    toml_keys(
        "",
        &toml::from_str(&full.to_toml()).unwrap(),
        &mut serialised,
    );
    let unset: Vec<_> = keys.difference(&serialised).collect();
    assert!(
        unset.is_empty(),
        "keys missing from the serialised form of EVERY_KEY_SET (set them there): {unset:?}"
    );
    assert_eq!(serialised, keys);
}

#[test]
fn the_configuration_reference_names_every_key_and_no_other() {
    let path = root().join("docs/reference/configuration.md");
    let text = fs::read_to_string(&path).expect("docs/reference/configuration.md");
    let rows = documented_keys(&text);
    let documented: BTreeSet<String> = rows.iter().cloned().collect();
    let twice: Vec<_> = documented
        .iter()
        .filter(|k| rows.iter().filter(|r| r == k).count() > 1)
        .collect();
    assert!(twice.is_empty(), "keys with more than one row: {twice:?}");

    let keys = config_keys();
    let missing: Vec<_> = keys.difference(&documented).collect();
    let removed: Vec<_> = documented.difference(&keys).collect();
    assert!(
        missing.is_empty(),
        "configuration keys without a row in {}: {missing:?}",
        path.display()
    );
    assert!(
        removed.is_empty(),
        "rows of {} that name no configuration key: {removed:?}",
        path.display()
    );
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The lines of a markdown file outside fenced code blocks.
fn prose_lines(text: &str) -> Vec<&str> {
    let mut in_fence = false;
    let mut lines = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            continue;
        }
        if !in_fence {
            lines.push(line);
        }
    }
    lines
}

/// The anchors of a markdown file's headings (a repeated heading gets `-1`, `-2`, ...).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    for line in prose_lines(text) {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let base = slug(&line[hashes..]);
        let mut anchor = base.clone();
        let mut n = 0;
        while seen.contains(&anchor) {
            n += 1;
            anchor = format!("{base}-{n}");
        }
        seen.insert(anchor);
    }
    seen
}

/// The targets of the inline links and images of a markdown file, outside code.
fn link_targets(text: &str) -> Vec<String> {
    let mut targets = Vec::new();
    for line in prose_lines(text) {
        // Drop inline code spans, whose brackets are no links.
        let prose: String = line
            .split('`')
            .enumerate()
            .filter(|(i, _)| i % 2 == 0)
            .map(|(_, part)| part)
            .collect::<Vec<_>>()
            .join(" ");
        let mut rest = prose.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let Some(end) = after.find(')') else { break };
            targets.push(after[..end].trim().to_string());
            rest = &after[end..];
        }
    }
    targets
}

fn markdown_files(dir: &Path, files: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            markdown_files(&path, files);
        } else if path.extension().is_some_and(|e| e == "md") {
            files.push(path);
        }
    }
}

#[test]
fn every_relative_link_of_the_documents_resolves() {
    let root = root();
    let mut files = vec![root.join("README.md")];
    markdown_files(&root.join("docs"), &mut files);
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in &files {
        let text = fs::read_to_string(file).unwrap();
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let resolved = if path.is_empty() {
                file.clone()
            } else {
                file.parent().unwrap().join(path)
            };
            checked += 1;
            let name = file.strip_prefix(&root).unwrap().display();
            if !resolved.exists() {
                broken.push(format!("{name}: {target} (no such file)"));
                continue;
            }
            if let Some(anchor) = anchor {
                let is_markdown = resolved.extension().is_some_and(|e| e == "md");
                if is_markdown && !anchors(&fs::read_to_string(&resolved).unwrap()).contains(anchor)
                {
                    broken.push(format!("{name}: {target} (no such heading)"));
                }
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} links found: is the parser right?"
    );
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}
