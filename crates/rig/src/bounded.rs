//! Reading input files with a size limit enforced while reading, not from the file's metadata:
//! a character device (`/dev/zero`), a pipe or a file that grows reports a size of 0 or less
//! than it holds, and must still stop at the limit after reading at most one byte more.
//!
//! Every reader of the tools uses these: the rig file ([`crate::Rig::read`]) and, in the
//! simulator, the scenario file, its profile CSVs, the tuned-parameter JSON, the identification
//! log and the `fis-eval` input. Each states its own limit; the errors are one line naming the
//! file and the limit.
//!
//! - [`read_to_string`]: a whole text file of at most `max_bytes` bytes;
//! - [`Lines`]: a CSV-like file line by line, at most `max_bytes` bytes in all and
//!   [`MAX_LINE_BYTES`] per line, so that memory stays at one line whatever the file holds.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// Longest line [`Lines`] accepts, bytes (a CSV row of the tools is at most a few hundred).
///
/// ```
/// use twinrotor_rig::bounded::{Lines, MAX_LINE_BYTES};
///
/// let long = vec![b'1'; MAX_LINE_BYTES as usize + 1];
/// let err = Lines::new(&long[..], "log.csv", u64::MAX, "log").next_line().unwrap_err();
/// assert_eq!(err.to_string(), "log.csv line 1: longer than 64 KiB, the limit of a line of a log");
/// ```
pub const MAX_LINE_BYTES: u64 = 64 * 1024;

/// `n` bytes, readable: `1 MiB`, `256 MiB`, `64 KiB`, else the number of bytes.
///
/// ```
/// use twinrotor_rig::bounded::bytes_text;
///
/// assert_eq!(bytes_text(256 << 20), "256 MiB");
/// assert_eq!(bytes_text(1000), "1000 bytes");
/// ```
pub fn bytes_text(n: u64) -> String {
    const UNITS: [(u64, &str); 3] = [(1 << 30, "GiB"), (1 << 20, "MiB"), (1 << 10, "KiB")];
    UNITS
        .iter()
        .find(|(size, _)| n >= *size && n.is_multiple_of(*size))
        .map_or_else(
            || format!("{n} bytes"),
            |(size, unit)| format!("{} {unit}", n / size),
        )
}

/// Why a bounded read failed: one line naming the file and, where one was passed, the limit.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("cannot read {shown}: {source}")]
    Io {
        /// The file as given.
        shown: String,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The file holds more than its limit.
    #[error("{shown}: larger than {}, the limit of a {what}", bytes_text(*max_bytes))]
    TooLarge {
        /// The file as given.
        shown: String,
        /// What the file is (e.g. "rig file").
        what: String,
        /// The limit, bytes.
        max_bytes: u64,
    },
    /// The file is not UTF-8 text.
    #[error("{shown}: not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 {
        /// The file as given.
        shown: String,
        /// Offset of the first invalid byte.
        offset: usize,
    },
    /// A line is longer than [`MAX_LINE_BYTES`].
    #[error(
        "{shown} line {line}: longer than {}, the limit of a line of a {what}",
        bytes_text(MAX_LINE_BYTES)
    )]
    LineTooLong {
        /// The file as given.
        shown: String,
        /// The line's 1-based number.
        line: usize,
        /// What the file is (e.g. "log").
        what: String,
    },
    /// A line is not UTF-8 text.
    #[error("{shown} line {line}: not UTF-8 text")]
    LineNotUtf8 {
        /// The file as given.
        shown: String,
        /// The line's 1-based number.
        line: usize,
    },
}

impl ReadError {
    fn io(shown: &str, source: std::io::Error) -> Self {
        Self::Io {
            shown: shown.to_string(),
            source,
        }
    }

    fn too_large(shown: &str, what: &str, max_bytes: u64) -> Self {
        Self::TooLarge {
            shown: shown.to_string(),
            what: what.to_string(),
            max_bytes,
        }
    }
}

/// The text of the file at `path`, a `what` (e.g. "rig file") of at most `max_bytes` bytes of
/// UTF-8. Reads at most `max_bytes + 1` bytes whatever the file is; the error is one line
/// naming the file and the limit.
///
/// ```
/// use twinrotor_rig::bounded::read_to_string;
///
/// let path = std::env::temp_dir().join(format!("bounded-doc-{}.txt", std::process::id()));
/// std::fs::write(&path, "abcd")?;
/// assert_eq!(read_to_string(&path, 4, "note")?, "abcd");
/// let err = read_to_string(&path, 3, "note").unwrap_err().to_string();
/// assert!(err.ends_with("larger than 3 bytes, the limit of a note"), "{err}");
/// std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_to_string(path: &Path, max_bytes: u64, what: &str) -> Result<String, ReadError> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| ReadError::io(&shown, e))?;
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| ReadError::io(&shown, e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(ReadError::too_large(&shown, what, max_bytes));
    }
    String::from_utf8(bytes).map_err(|e| ReadError::NotUtf8 {
        offset: e.utf8_error().valid_up_to(),
        shown,
    })
}

/// A text source read line by line within limits: at most `max_bytes` bytes in all and
/// [`MAX_LINE_BYTES`] per line. Each error is one line naming the source and the limit.
///
/// ```
/// use twinrotor_rig::bounded::Lines;
///
/// let mut lines = Lines::new(&b"t_s,u\r\n0.0,1.5\n"[..], "run.csv", 1 << 20, "CSV");
/// assert_eq!(lines.next_line()?, Some((1, "t_s,u"))); // line end dropped, CR too
/// assert_eq!(lines.next_line()?, Some((2, "0.0,1.5")));
/// assert_eq!(lines.next_line()?, None);
/// let mut small = Lines::new(&b"t_s,u\n0.0,1.5\n"[..], "run.csv", 8, "CSV");
/// small.next_line()?;
/// assert_eq!(small.next_line().unwrap_err().to_string(), "run.csv: larger than 8 bytes, the limit of a CSV");
/// # Ok::<(), twinrotor_rig::bounded::ReadError>(())
/// ```
pub struct Lines<R> {
    reader: BufReader<R>,
    shown: String,
    what: String,
    max_bytes: u64,
    read: u64,
    number: usize,
    line: Vec<u8>,
}

impl Lines<std::fs::File> {
    /// Open the file at `path`, a `what` (e.g. "profile CSV") of at most `max_bytes` bytes.
    pub fn open(path: &Path, max_bytes: u64, what: &str) -> Result<Self, ReadError> {
        let shown = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| ReadError::io(&shown, e))?;
        Ok(Self::new(file, &shown, max_bytes, what))
    }
}

impl<R: Read> Lines<R> {
    /// Read `source`, shown as `shown` in errors, a `what` of at most `max_bytes` bytes.
    pub fn new(source: R, shown: &str, max_bytes: u64, what: &str) -> Self {
        Self {
            reader: BufReader::new(source),
            shown: shown.to_string(),
            what: what.to_string(),
            max_bytes,
            read: 0,
            number: 0,
            line: Vec::new(),
        }
    }

    /// How the source is named in errors (the path as given).
    pub fn shown(&self) -> &str {
        &self.shown
    }

    /// The next line (1-based number, text without the line end), `None` at the end.
    pub fn next_line(&mut self) -> Result<Option<(usize, &str)>, ReadError> {
        self.line.clear();
        let n = (&mut self.reader)
            .take(MAX_LINE_BYTES + 1)
            .read_until(b'\n', &mut self.line)
            .map_err(|e| ReadError::io(&self.shown, e))?;
        if n == 0 {
            return Ok(None);
        }
        self.number += 1;
        self.read += n as u64;
        if self.read > self.max_bytes {
            return Err(ReadError::too_large(
                &self.shown,
                &self.what,
                self.max_bytes,
            ));
        }
        if self.line.last() == Some(&b'\n') {
            self.line.pop();
            if self.line.last() == Some(&b'\r') {
                self.line.pop();
            }
        } else if n as u64 > MAX_LINE_BYTES {
            return Err(ReadError::LineTooLong {
                shown: self.shown.clone(),
                line: self.number,
                what: self.what.clone(),
            });
        }
        let text = std::str::from_utf8(&self.line).map_err(|_| ReadError::LineNotUtf8 {
            shown: self.shown.clone(),
            line: self.number,
        })?;
        Ok(Some((self.number, text)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, contents: &[u8]) -> std::path::PathBuf {
        let path = std::env::temp_dir().join(format!("bounded-{}-{name}", std::process::id()));
        std::fs::write(&path, contents).unwrap();
        path
    }

    #[test]
    fn a_file_at_the_limit_reads_one_byte_more_does_not() {
        let path = temp("exact", b"abcd");
        assert_eq!(read_to_string(&path, 4, "test file").unwrap(), "abcd");
        let e = read_to_string(&path, 3, "test file")
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with("larger than 3 bytes, the limit of a test file"),
            "{e}"
        );
        assert!(e.contains(&path.display().to_string()), "{e}");
        std::fs::remove_file(&path).unwrap();
        assert!(
            read_to_string(&path, 3, "test file")
                .unwrap_err()
                .to_string()
                .starts_with("cannot read")
        );
    }

    /// A character device reports size 0 and never ends: the limit stops it.
    #[test]
    fn dev_zero_stops_at_the_limit() {
        let zero = Path::new("/dev/zero");
        if !zero.exists() {
            return;
        }
        let e = read_to_string(zero, 1 << 20, "scenario file")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "/dev/zero: larger than 1 MiB, the limit of a scenario file"
        );
        let mut lines = Lines::open(zero, 1 << 30, "log").unwrap();
        let e = lines.next_line().unwrap_err().to_string();
        assert_eq!(
            e,
            "/dev/zero line 1: longer than 64 KiB, the limit of a line of a log"
        );
    }

    #[test]
    fn lines_are_numbered_and_bounded_in_all() {
        let text = b"a,b\r\n1,2\n\n3,4";
        let mut lines = Lines::new(&text[..], "x.csv", 100, "CSV");
        let mut got = Vec::new();
        while let Some((n, line)) = lines.next_line().unwrap() {
            got.push((n, line.to_string()));
        }
        let expected = [(1, "a,b"), (2, "1,2"), (3, ""), (4, "3,4")];
        assert_eq!(got, expected.map(|(n, l)| (n, l.to_string())));
        let mut short = Lines::new(&text[..], "x.csv", 6, "CSV");
        assert!(short.next_line().unwrap().is_some());
        let e = short.next_line().unwrap_err().to_string();
        assert_eq!(e, "x.csv: larger than 6 bytes, the limit of a CSV");
        let long = vec![b'1'; MAX_LINE_BYTES as usize];
        let mut exact = Lines::new(&long[..], "y", u64::MAX, "CSV");
        assert_eq!(
            exact.next_line().unwrap().map(|(_, l)| l.len()),
            Some(long.len())
        );
        let longer = [&long[..], b"2\n"].concat();
        let e = Lines::new(&longer[..], "y", u64::MAX, "CSV")
            .next_line()
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("y line 1: longer than 64 KiB"), "{e}");
    }

    #[test]
    fn sizes_read_as_units() {
        assert_eq!(bytes_text(1 << 20), "1 MiB");
        assert_eq!(bytes_text(256 << 20), "256 MiB");
        assert_eq!(bytes_text(64 << 20), "64 MiB");
        assert_eq!(bytes_text(1000), "1000 bytes");
        assert_eq!(bytes_text(1 << 30), "1 GiB");
    }
}
