//! Reading an MSH file's bytes: a position in them ([`Cursor`]) and one record ([`Record`]),
//! the values of one line in ASCII or the next raw numbers in binary, with the byte order and
//! `size_t` width the file announces ([`Encoding`]); a [`Fault`] says what is wrong where.

use super::Problem;

/// A problem and where it is, before the file's name is added.
pub(super) struct Fault {
    pub(super) section: String,
    pub(super) item: String,
    pub(super) problem: Problem,
}

pub(super) fn fault(section: &str, item: impl Into<String>, problem: Problem) -> Fault {
    Fault {
        section: section.to_string(),
        item: item.into(),
        problem,
    }
}

/// At most 40 characters of `bytes`, for messages.
pub(super) fn shown(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let mut out: String = text.chars().take(40).collect();
    if text.chars().nth(40).is_some() {
        out.push('…');
    }
    out
}

/// The byte order and `size_t` width of a binary file; ASCII files have none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Encoding {
    Ascii,
    Binary { little_endian: bool, size_t: usize },
}

/// A position in the file's bytes.
pub(super) struct Cursor<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
}

impl<'a> Cursor<'a> {
    fn skip_whitespace(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    pub(super) fn at_end(&mut self) -> bool {
        self.skip_whitespace();
        self.pos >= self.bytes.len()
    }

    /// The next line that is not blank, without its line break; `None` at the end.
    pub(super) fn line(&mut self) -> Option<&'a [u8]> {
        if self.at_end() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let len = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos += (len + 1).min(rest.len());
        Some(&rest[..len])
    }

    pub(super) fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.pos.checked_add(n)?;
        let out = self.bytes.get(self.pos..end)?;
        self.pos = end;
        Some(out)
    }

    /// Moves past the line `marker` that starts a line (at or after the cursor).
    pub(super) fn skip_past_line(&mut self, marker: &[u8]) -> bool {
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
pub(super) struct Record<'c, 'a> {
    cursor: &'c mut Cursor<'a>,
    encoding: Encoding,
    pub(super) line: &'a [u8],
}

impl<'c, 'a> Record<'c, 'a> {
    /// The next record; `what` names it if the file ends first.
    pub(super) fn next(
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
    pub(super) fn token(&mut self, what: &'static str) -> Result<&'a [u8], Problem> {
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
    pub(super) fn size(&mut self, what: &'static str) -> Result<u64, Problem> {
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
    pub(super) fn count(&mut self, what: &'static str) -> Result<usize, Problem> {
        let n = self.size(what)?;
        usize::try_from(n).map_err(|_| Problem::Expected {
            expected: format!("a count that fits in memory for the {what}"),
            found: n.to_string(),
        })
    }

    /// A signed 4-byte integer (`int`).
    pub(super) fn int(&mut self, what: &'static str) -> Result<i32, Problem> {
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
    pub(super) fn float(&mut self, what: &'static str) -> Result<f64, Problem> {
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
    pub(super) fn end(mut self) -> Result<(), Problem> {
        match self.token("end") {
            Ok(extra) => Err(Problem::Trailing(shown(extra))),
            Err(_) => Ok(()),
        }
    }
}
