//! results.csv: one row per design, keyed by its index. Rows are appended per batch in one
//! write and fsynced, so a killed run leaves complete rows plus at most one torn last line,
//! which [`load`] cuts off. Every field is on one line (error messages lose their line
//! breaks), and numbers print in Rust's shortest round-trip form, so a row read back and
//! written again is the same bytes.
//!
//! A row read back is checked before a resumed run keeps it: its swept values must be those
//! its design index gives in this spec's design list, and its last cell, `row_digest`, must
//! be the digest of its other cells and the spec's table digest. The digest is written with
//! the row, in the same line and the same append, so it needs no other file and survives a
//! killed run exactly as the row does; a merge writes the same bytes as a single run. It
//! catches a value edited by hand (`reachable`, `error`, a summary field), which the spec
//! alone cannot, and a row copied from a sweep with another grid; it is FNV-1a, not a
//! keyed hash, so it does not stop someone who recomputes it on purpose.

use std::io::Write;
use std::path::Path;

use super::error::SweepError;
use super::fields::Field;
use super::spec::{fnv1a, SweepSpec};
use deltaspace_model::{excerpt, EXCERPT_CHARS};

/// The last column: the digest of the row's other cells (see the module's documentation).
pub const DIGEST_COLUMN: &str = "row_digest";

/// One design's row. `fields` is `None` for a design that failed validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub design: u64,
    /// The swept values, in `[params]` order.
    pub values: Vec<f64>,
    pub error: Option<String>,
    /// Values of the spec's [`SweepSpec::columns`], in order.
    pub fields: Option<Vec<Option<f64>>>,
}

/// The column names: design, the parameters, error, every summary field path of the spec
/// (the `dynamics.*` ones with `accel_mm_s2`), row_digest.
pub fn header(spec: &SweepSpec) -> Vec<String> {
    std::iter::once("design".to_string())
        .chain(spec.params.iter().map(|p| p.name.clone()))
        .chain(std::iter::once("error".to_string()))
        .chain(spec.columns().iter().map(|f| f.path.to_string()))
        .chain(std::iter::once(DIGEST_COLUMN.to_string()))
        .collect()
}

/// The digest of a row's cells (all but the digest itself) under `key`, the table digest.
fn row_digest(key: &str, cells: &[String]) -> String {
    let body = csv_line(cells);
    fnv1a(format!("{key}\n{body}").as_bytes())
}

fn csv_line(fields: &[String]) -> String {
    let mut writer = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    writer.write_record(fields).expect("writing to memory");
    String::from_utf8(writer.into_inner().expect("writing to memory")).expect("UTF-8 fields")
}

impl Row {
    fn record(&self, columns: &[Field]) -> Vec<String> {
        let mut out = vec![self.design.to_string()];
        out.extend(self.values.iter().map(|v| v.to_string()));
        out.push(
            self.error
                .as_deref()
                .unwrap_or("")
                .replace(['\n', '\r'], " "),
        );
        match &self.fields {
            Some(values) => out.extend(columns.iter().zip(values).map(
                |(field, value)| match value {
                    None => String::new(),
                    Some(v) if field.count => (*v as u64).to_string(),
                    Some(v) => v.to_string(),
                },
            )),
            None => out.extend(columns.iter().map(|_| String::new())),
        }
        out
    }

    /// The row as one CSV line of a table with `columns` (see [`SweepSpec::columns`]), its
    /// digest under `key` (the table digest) last, newline included.
    pub fn line(&self, key: &str, columns: &[Field]) -> String {
        let mut cells = self.record(columns);
        let digest = row_digest(key, &cells);
        cells.push(digest);
        csv_line(&cells)
    }

    /// Parses one line written by [`Row::line`] for `spec` (table digest `key`), checking its
    /// swept values against the design list and its digest against its cells; the error
    /// says what is wrong.
    fn check(line: &str, spec: &SweepSpec, key: &str) -> Result<Row, String> {
        let (row, digest) = Row::parse(line, spec.params.len(), spec.columns().len())
            .ok_or_else(|| "it is not a row of this sweep".to_string())?;
        let total = spec.design_count();
        if row.design >= total {
            return Err(format!(
                "design {} is not a design of this sweep (0..{total})",
                row.design
            ));
        }
        let expected = spec.design_values(row.design);
        for ((param, found), wanted) in spec.params.iter().zip(&row.values).zip(&expected) {
            if found.to_bits() != wanted.to_bits() {
                return Err(format!(
                    "design {} has {} = {found}, but design {} of this spec has {} = {wanted} \
                     (values {}); the row was edited or is another sweep's",
                    row.design,
                    param.name,
                    row.design,
                    param.name,
                    excerpt(&serde_json::json!(param.values).to_string(), EXCERPT_CHARS)
                ));
            }
        }
        if row_digest(key, &row.record(spec.columns())) != digest {
            return Err(format!(
                "design {}: its cells do not match its {DIGEST_COLUMN} (a value such as \
                 reachable or error was edited after the row was written, or the row is \
                 another sweep's)",
                row.design
            ));
        }
        Ok(row)
    }

    /// Parses one line written by [`Row::line`] for a spec with `params` parameters and
    /// `columns` summary fields: the row, and its digest cell as written.
    fn parse(line: &str, params: usize, columns: usize) -> Option<(Row, String)> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(line.as_bytes());
        let mut record = reader.records().next()?.ok()?;
        if record.len() != 3 + params + columns {
            return None;
        }
        let digest = record.get(record.len() - 1)?.to_string();
        record.truncate(record.len() - 1);
        let number = |text: &str| text.parse::<f64>().ok().filter(|v| v.is_finite());
        let design = record.get(0)?.parse().ok()?;
        let values = (1..=params)
            .map(|i| number(record.get(i)?))
            .collect::<Option<Vec<f64>>>()?;
        let error = Some(record.get(params + 1)?.to_string()).filter(|e| !e.is_empty());
        let cells: Vec<&str> = (params + 2..record.len())
            .map(|i| record.get(i).unwrap_or(""))
            .collect();
        let fields = if error.is_some() {
            cells.iter().all(|c| c.is_empty()).then_some(None)?
        } else {
            let parsed = cells
                .iter()
                .map(|c| match c.is_empty() {
                    true => Some(None),
                    false => number(c).map(Some),
                })
                .collect::<Option<Vec<Option<f64>>>>()?;
            Some(parsed)
        };
        Some((
            Row {
                design,
                values,
                error,
                fields,
            },
            digest,
        ))
    }
}

/// What [`load`] found.
pub struct Loaded {
    pub rows: Vec<Row>,
    /// Bytes of a torn last line (a killed append) that were cut off.
    pub discarded_bytes: u64,
    /// Whether the file exists with its header (else [`create`] it).
    pub has_header: bool,
}

/// Reads the rows of `path` (none if it does not exist), leaving the file as it is. A last
/// line without its newline is the torn tail of a killed append: it is not a row, and
/// [`Loaded::discarded_bytes`] counts it. Any other line that is not a row of this spec (see
/// [`Row::check`]), or a header that is not this spec's, is refused.
pub fn read(path: &Path, spec: &SweepSpec) -> Result<Loaded, SweepError> {
    let text = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => {
            return Ok(Loaded {
                rows: Vec::new(),
                discarded_bytes: 0,
                has_header: false,
            })
        }
        Err(err) => return Err(read_error(path, err)),
    };
    let refuse = |message: String| SweepError::Resume {
        dir: path.display().to_string(),
        message,
    };
    let complete = text
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |at| at + 1);
    let body = std::str::from_utf8(&text[..complete])
        .map_err(|_| refuse("results.csv is not UTF-8 text".into()))?;
    let mut lines = body.lines();
    let expected = csv_line(&header(spec));
    match lines.next() {
        Some(first) if first == expected.trim_end() => {}
        Some(first) => {
            return Err(refuse(format!(
                "its columns are not those of this spec (other [params]?): {}",
                excerpt(first, 2 * EXCERPT_CHARS)
            )))
        }
        None if text.is_empty() => {
            return Ok(Loaded {
                rows: Vec::new(),
                discarded_bytes: 0,
                has_header: false,
            })
        }
        None => return Err(refuse("results.csv has no header line".into())),
    }
    let key = spec.table_hash();
    let mut rows = Vec::new();
    for (number, line) in lines.enumerate() {
        let row = Row::check(line, spec, &key).map_err(|why| {
            refuse(format!(
                "line {}: {why}: {}",
                number + 2,
                excerpt(line, 2 * EXCERPT_CHARS)
            ))
        })?;
        rows.push(row);
    }
    Ok(Loaded {
        rows,
        discarded_bytes: (text.len() - complete) as u64,
        has_header: true,
    })
}

/// [`read`], then cuts a torn last line off the file, so that appends continue after the
/// last complete row.
pub fn load(path: &Path, spec: &SweepSpec) -> Result<Loaded, SweepError> {
    let loaded = read(path, spec)?;
    if loaded.discarded_bytes > 0 {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|err| SweepError::write(path, err))?;
        let length = file
            .metadata()
            .map_err(|err| SweepError::write(path, err))?
            .len();
        file.set_len(length - loaded.discarded_bytes)
            .and_then(|()| file.sync_all())
            .map_err(|err| SweepError::write(path, err))?;
    }
    Ok(loaded)
}

fn read_error(path: &Path, err: std::io::Error) -> SweepError {
    SweepError::Read {
        path: path.display().to_string(),
        message: err.to_string(),
    }
}

/// Starts `path` with the header only (atomically).
pub fn create(path: &Path, spec: &SweepSpec) -> Result<(), SweepError> {
    let header = csv_line(&header(spec));
    crate::write_atomic(path, |w| w.write_all(header.as_bytes()))
        .map_err(|err| SweepError::from_output(path, err))
}

/// Appends one batch of rows of `spec` in a single write, then fsyncs.
pub fn append(path: &Path, spec: &SweepSpec, rows: &[Row]) -> Result<(), SweepError> {
    let key = spec.table_hash();
    let bytes: String = rows
        .iter()
        .map(|row| row.line(&key, spec.columns()))
        .collect();
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|err| SweepError::write(path, err))?;
    file.write_all(bytes.as_bytes())
        .and_then(|()| file.sync_data())
        .map_err(|err| SweepError::write(path, err))
}

/// Rewrites `path` atomically with `rows` sorted by design index.
pub fn write_sorted(path: &Path, spec: &SweepSpec, rows: &mut [Row]) -> Result<(), SweepError> {
    rows.sort_by_key(|row| row.design);
    let header = csv_line(&header(spec));
    let key = spec.table_hash();
    crate::write_atomic(path, |w| {
        w.write_all(header.as_bytes())?;
        for row in rows.iter() {
            w.write_all(row.line(&key, spec.columns()).as_bytes())?;
        }
        Ok(())
    })
    .map_err(|err| SweepError::from_output(path, err))
}
