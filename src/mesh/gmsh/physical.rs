//! The physical groups of an MSH file: `$PhysicalNames` (each group's name) and `$Entities`
//! (the physical groups of each curve).

use super::Problem;
use super::records::{Cursor, Encoding, Fault, Record, fault, shown};
use super::sections::File;

impl File {
    /// `$PhysicalNames`, ASCII even in binary files: a count, then `dim tag "name"` lines.
    pub(super) fn read_physical_names(&mut self, cursor: &mut Cursor) -> Result<(), Fault> {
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
    pub(super) fn read_entities(
        &mut self,
        cursor: &mut Cursor,
        encoding: Encoding,
    ) -> Result<(), Fault> {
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
}
