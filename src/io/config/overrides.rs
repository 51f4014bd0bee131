//! `--set KEY=VALUE` overrides applied to the TOML table, and the words of errors: the key
//! and line they point at, serde's messages in TOML's terms, and a "did you mean".

use super::*;

/// A number as a user writes it: plain decimals for ordinary magnitudes, the shortest
/// exponent form otherwise (`1e308`, not 309 digits).
pub fn shown(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Serde's messages in the user's words: TOML types for Rust ones, and a "did you mean"
/// for a misspelt key or value.
pub(crate) fn humanise(message: &str) -> String {
    let mut text = message.to_string();
    for (rust, user) in [
        ("expected usize", "expected a whole number of at least 0"),
        ("expected u64", "expected a whole number of at least 0"),
        ("expected u32", "expected a whole number of at least 0"),
        ("expected i64", "expected a whole number"),
        ("expected f64", "expected a number"),
        ("expected a sequence", "expected an array"),
        ("expected a map", "expected a table"),
        (
            "invalid length 3, expected fewer elements in array",
            "expected 2 numbers, got 3",
        ),
    ] {
        text = text.replace(rust, user);
    }
    // `expected struct MeshConfig` → `expected a table`.
    while let Some(i) = text.find("expected struct ") {
        let end = text[i + 16..]
            .find(|c: char| !c.is_alphanumeric())
            .map_or(text.len(), |e| i + 16 + e);
        text.replace_range(i..end, "expected a table");
    }
    if let Some(suggestion) = did_you_mean(&text) {
        text.push_str(&format!("; did you mean `{suggestion}`?"));
    }
    text
}

/// For "unknown field `nxx`, expected one of `kind`, `nx`, …" (or a variant), the closest
/// expected name, when one is within a third of the word's length in edits.
pub(crate) fn did_you_mean(message: &str) -> Option<String> {
    let rest = message
        .split_once("unknown field `")
        .or_else(|| message.split_once("unknown variant `"))?
        .1;
    let (word, rest) = rest.split_once('`')?;
    let candidates = rest.split_once("expected")?.1;
    candidates
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, _)| *d > 0 && *d <= (word.chars().count() / 3).max(1))
        .min()
        .map(|(_, c)| c.to_string())
}

/// Levenshtein distance between two words.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != *cb));
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// The dotted keys of every value in `table` (arrays of tables as one key each:
/// `thickness.segments`).
pub(crate) fn leaf_keys(table: &toml::Table) -> Vec<String> {
    pub(crate) fn walk(prefix: &str, table: &toml::Table, out: &mut Vec<String>) {
        for (k, v) in table {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(t) => walk(&key, t, out),
                _ => out.push(key),
            }
        }
    }
    let mut out = Vec::new();
    walk("", table, &mut out);
    out
}

/// The first key of `table` that cannot be read on its own, with the message, when the
/// whole table cannot be read: each key alone in an otherwise empty configuration.
pub(crate) fn blame_key(table: &toml::Table) -> Option<(String, String)> {
    Config::deserialize(toml::Value::Table(table.clone())).err()?;
    for key in leaf_keys(table) {
        let mut alone = toml::Table::new();
        let mut from = table;
        let mut to = &mut alone;
        let parts: Vec<&str> = key.split('.').collect();
        for (i, part) in parts.iter().enumerate() {
            let value = from.get(*part)?;
            if i + 1 == parts.len() {
                to.insert(part.to_string(), value.clone());
            } else {
                from = value.as_table()?;
                to = to
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()?;
            }
        }
        if let Err(e) = Config::deserialize(toml::Value::Table(alone)) {
            return Some((key, humanise(e.message().trim_end())));
        }
    }
    None
}

/// Applies one `KEY=VALUE` override to a TOML table. The value is read as a TOML value
/// (`10`, `0.5`, `true`, `[1, 2]`, `"text"`); anything else is taken as a bare string.
pub(crate) fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), ConfigError> {
    let bad = |message: String| ConfigError {
        key: None,
        location: Some(format!("--set {assignment}")),
        message,
    };
    let (key, value) = assignment
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE, e.g. --set mesh.nx=100".to_string()))?;
    let key = key.trim();
    let value = value.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
        return Err(bad(format!("`{key}` is not a dotted key such as mesh.nx")));
    }
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut current = table;
    for part in &parts[..parts.len() - 1] {
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(t) => t,
            _ => return Err(bad(format!("`{part}` in `{key}` is not a table"))),
        };
    }
    current.insert(parts[parts.len() - 1].to_string(), parsed);
    Ok(())
}

/// The 1-based line on which a dotted key (`mesh.nx`, `thickness.segments[1].height`) is
/// set in a TOML text, found by following `[table]` headers and `key =` lines.
pub fn find_key_line(text: &str, dotted: &str) -> Option<usize> {
    // Split `thickness.segments[1].height` into the table path and the array index.
    let (path, index, leaf) = match dotted.find('[') {
        Some(open) => {
            let close = dotted.find(']')?;
            let index: usize = dotted[open + 1..close].parse().ok()?;
            let leaf = dotted[close + 1..].trim_start_matches('.');
            (&dotted[..open], Some(index), leaf)
        }
        None => {
            let (table, leaf) = dotted.rsplit_once('.').unwrap_or(("", dotted));
            (table, None, leaf)
        }
    };
    let mut table = String::new();
    let mut array_count: usize = 0;
    let mut in_wanted = path.is_empty() && index.is_none();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            table = name.trim().to_string();
            if Some(table.as_str()) == Some(path) && index.is_some() {
                in_wanted = index == Some(array_count);
                array_count += 1;
            } else {
                in_wanted = false;
            }
            continue;
        }
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = name.trim().to_string();
            in_wanted = index.is_none() && table == path;
            continue;
        }
        if let Some((k, _)) = line.split_once('=') {
            let k = k.trim().trim_matches('"');
            if leaf.is_empty() && in_wanted {
                return Some(n + 1);
            }
            if in_wanted && k == leaf {
                return Some(n + 1);
            }
            // Dotted keys written in a parent table: `mesh.nx = 10` at the top level.
            if index.is_none() {
                let full = if table.is_empty() {
                    k.to_string()
                } else {
                    format!("{table}.{k}")
                };
                if full == dotted {
                    return Some(n + 1);
                }
            }
        }
    }
    None
}

/// Puts the keys of `over` into `table`: a table into the table of the same name, key by
/// key; any other value (an array of tables such as `[[loads]]` included) replaces the
/// value there.
pub(crate) fn merge_tables(table: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (table.get_mut(&key), value) {
            (Some(toml::Value::Table(inner)), toml::Value::Table(value)) => {
                merge_tables(inner, value)
            }
            (_, value) => {
                table.insert(key, value);
            }
        }
    }
}
