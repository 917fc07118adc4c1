//! Batch conversions over CSV (`ik`, `fk`, `forces`): one output row per input line, in
//! order, streamed: each line is read, converted and written before the next is read, so
//! memory stays flat in the row count. A failing row fills the `error` column and the batch
//! goes on; the counts say whether any row failed. What a conversion reads, adds and does
//! per row is its [`BatchSpec`]; everything else here is shared.
//!
//! The input is read line by line (a record is one line: a quoted field may hold commas and
//! `""`, not a line break). A line longer than [`CSV_LINE_CAP`] is skipped to its end without
//! being held and becomes an error row naming its line, as do a blank line, a line with more
//! fields than the header, a line that is not UTF-8 and one with an unclosed quote. A header
//! that is missing, names a column twice or lacks a needed column refuses the whole batch.
//! Every message quotes at most a short excerpt of a field.

use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;

use crate::input::{size_words, CSV_LINE_CAP};
use crate::{write_atomic, Error};
use deltaspace_model::{excerpt, EXCERPT_CHARS};

/// The function of one row: the values of the needed columns (in `input_columns` order)
/// and of the optional ones (`None` where the header lacks the column or the cell is
/// empty) → one value per output column, written into the last slice; or the row's error.
pub type RowFn<'a> = dyn Fn(&[f64], &[Option<f64>], &mut [f64]) -> Result<(), String> + 'a;

/// One batch conversion: which columns it reads, which it adds, and the function per row.
pub struct BatchSpec<'a> {
    /// Columns every header must have and every row must fill with a finite number.
    pub input_columns: &'a [&'static str],
    /// Columns a header may have; a row's cell in one is empty or a finite number.
    pub optional_columns: &'a [&'static str],
    pub output_columns: &'a [&'static str],
    pub convert: &'a RowFn<'a>,
}

impl<'a> BatchSpec<'a> {
    /// A conversion of three needed columns to three, such as `ik` and `fk`.
    pub fn three(
        input_columns: &'a [&'static str; 3],
        output_columns: &'a [&'static str; 3],
        convert: &'a RowFn<'a>,
    ) -> Self {
        BatchSpec {
            input_columns,
            optional_columns: &[],
            output_columns,
            convert,
        }
    }
}

/// How many rows a batch read, and how many of them failed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BatchCounts {
    pub rows: usize,
    pub failed: usize,
}

/// Converts the CSV `input` ('-' = stdin) row by row into `output` ('-' or none = stdout;
/// a file is written atomically, so a failed batch leaves none).
pub fn run_batch(
    spec: &BatchSpec,
    input: &Path,
    output: Option<&Path>,
    json: bool,
) -> Result<BatchCounts, Error> {
    let origin = input.display().to_string();
    let source: Box<dyn Read> = if input == Path::new("-") {
        Box::new(std::io::stdin().lock())
    } else {
        Box::new(std::fs::File::open(input).map_err(|err| Error::io(&origin, err))?)
    };
    let mut lines = Lines::new(BufReader::with_capacity(1 << 16, source), CSV_LINE_CAP);
    let headers = read_header(&mut lines).map_err(|message| Error::input(&origin, message))?;
    let index = column_indices(&headers, spec.input_columns)
        .map_err(|message| Error::input(&origin, message))?;
    // The output repeats the input's columns and adds its own: one named like an output
    // column would make a header with that name twice, which this reader itself refuses.
    let added = spec.output_columns.iter().copied().chain(["error"]);
    if let Some(name) = added
        .clone()
        .find(|name| position(&headers, name).is_some())
    {
        return Err(Error::input(
            &origin,
            format!(
                "the header has a column '{name}', which the output adds (it adds {}): rename \
                 or drop that column",
                added.collect::<Vec<_>>().join(",")
            ),
        ));
    }
    let optional = spec
        .optional_columns
        .iter()
        .map(|name| position(&headers, name))
        .collect();
    let batch = Batch {
        spec,
        headers: &headers,
        index,
        optional,
        json,
    };
    // An input error in the middle of the stream aborts the output (no file is left); it is
    // reported as an error of the input, not of the output.
    let mut input_failure = None;
    let mut counts = BatchCounts::default();
    let mut fill = |writer: &mut dyn Write| match batch.stream(&mut lines, writer) {
        Ok(done) => {
            counts = done;
            Ok(())
        }
        Err(Failure::Output(err)) => Err(err),
        Err(Failure::Input(err)) => {
            let copy = std::io::Error::new(err.kind(), err.to_string());
            input_failure = Some(err);
            Err(copy)
        }
    };
    let written = match output {
        Some(path) if path != Path::new("-") => write_atomic(path, &mut fill).map_err(Error::from),
        _ => {
            let stdout = std::io::stdout();
            let mut writer = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
            fill(&mut writer)
                .and_then(|()| writer.flush())
                .map_err(|err| Error::io("stdout", err))
        }
    };
    match (written, input_failure) {
        (_, Some(err)) => Err(Error::io(&origin, err)),
        (Err(err), None) => Err(err),
        (Ok(()), None) => Ok(counts),
    }
}

/// Why streaming stopped: reading the input or writing the output failed.
enum Failure {
    Input(std::io::Error),
    Output(std::io::Error),
}

/// One input line: its bytes (line break removed), or only its length when it is over the
/// cap (the bytes were skipped, never held).
enum Line<'a> {
    Text(&'a [u8]),
    TooLong { bytes: u64 },
}

/// The longest line skipped to its end (an error row); a longer one ends the batch.
const SKIP_CAP: u64 = 64 << 20;

/// The lines of a CSV input, each at most `cap` bytes held at once.
struct Lines<R> {
    reader: R,
    cap: usize,
    buffer: Vec<u8>,
    /// 1-based number of the line last read.
    number: u64,
}

impl<R: BufRead> Lines<R> {
    fn new(reader: R, cap: usize) -> Self {
        Lines {
            reader,
            cap,
            buffer: Vec::new(),
            number: 0,
        }
    }

    fn next_line(&mut self) -> std::io::Result<Option<Line<'_>>> {
        self.buffer.clear();
        let read = (&mut self.reader)
            .take(self.cap as u64 + 1)
            .read_until(b'\n', &mut self.buffer)?;
        if read == 0 {
            return Ok(None);
        }
        self.number += 1;
        if self.buffer.last() == Some(&b'\n') {
            self.buffer.pop();
            if self.buffer.last() == Some(&b'\r') {
                self.buffer.pop();
            }
        } else if self.buffer.len() > self.cap {
            let bytes = read as u64 + self.skip_line()?;
            self.buffer.clear();
            return Ok(Some(Line::TooLong { bytes }));
        }
        Ok(Some(Line::Text(&self.buffer)))
    }

    /// Reads past the rest of the current line without keeping it: the bytes before its
    /// line break (or the end of the input). A line that goes on past [`SKIP_CAP`] (an
    /// endless input such as /dev/zero) is not a CSV line: an error, not an endless read.
    fn skip_line(&mut self) -> std::io::Result<u64> {
        let mut skipped = 0;
        loop {
            if skipped > SKIP_CAP {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!(
                        "line {} goes on for more than {} without a line break: not a CSV \
                         input",
                        self.number,
                        size_words(SKIP_CAP)
                    ),
                ));
            }
            let buffer = match self.reader.fill_buf() {
                Ok(buffer) => buffer,
                Err(err) if err.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(err) => return Err(err),
            };
            if buffer.is_empty() {
                return Ok(skipped);
            }
            match buffer.iter().position(|&byte| byte == b'\n') {
                Some(at) => {
                    self.reader.consume(at + 1);
                    return Ok(skipped + at as u64);
                }
                None => {
                    let length = buffer.len();
                    self.reader.consume(length);
                    skipped += length as u64;
                }
            }
        }
    }
}

/// The header line's column names, trimmed; each may appear once (compared as the columns
/// are looked up, ignoring ASCII case).
fn read_header<R: BufRead>(lines: &mut Lines<R>) -> Result<Vec<String>, String> {
    let line = match lines.next_line() {
        Err(err) => return Err(format!("cannot read the header line: {err}")),
        Ok(None) => return Err("the input is empty; expected a header line such as x,y,z".into()),
        Ok(Some(Line::TooLong { bytes })) => {
            return Err(format!(
                "the header line is {bytes} bytes long; accepted: lines of at most {} ({} \
                 bytes)",
                size_words(CSV_LINE_CAP as u64),
                CSV_LINE_CAP
            ))
        }
        Ok(Some(Line::Text(bytes))) => bytes,
    };
    let line = line.strip_prefix("\u{feff}".as_bytes()).unwrap_or(line);
    let text = std::str::from_utf8(line).map_err(|err| {
        format!(
            "the header line is not UTF-8 text (invalid byte at offset {})",
            err.valid_up_to()
        )
    })?;
    let mut fields = Fields::default();
    fields
        .split(text)
        .map_err(|why| format!("the header line: {why}"))?;
    let headers: Vec<String> = (0..fields.len())
        .map(|i| fields.get(i).to_string())
        .collect();
    for (second, name) in headers.iter().enumerate() {
        if let Some(first) = headers[..second]
            .iter()
            .position(|other| other.eq_ignore_ascii_case(name))
        {
            return Err(format!(
                "the header names column '{}' twice (columns {} and {}); each column may \
                 appear once",
                excerpt(name, EXCERPT_CHARS),
                first + 1,
                second + 1
            ));
        }
    }
    Ok(headers)
}

fn position(headers: &[String], name: &str) -> Option<usize> {
    headers
        .iter()
        .position(|header| header.eq_ignore_ascii_case(name))
}

fn column_indices(headers: &[String], wanted: &[&str]) -> Result<Vec<usize>, String> {
    wanted
        .iter()
        .map(|name| {
            position(headers, name).ok_or_else(|| {
                format!(
                    "the header has no column '{name}' (expected columns {}; found {})",
                    wanted.join(","),
                    excerpt(&headers.join(","), 2 * EXCERPT_CHARS)
                )
            })
        })
        .collect()
}

/// The fields of one line, unquoted and trimmed, in one reused buffer.
#[derive(Default)]
struct Fields {
    text: String,
    /// Each field's byte range in `text`.
    ranges: Vec<(usize, usize)>,
}

impl Fields {
    fn len(&self) -> usize {
        self.ranges.len()
    }

    fn get(&self, i: usize) -> &str {
        let (start, end) = self.ranges[i];
        &self.text[start..end]
    }

    /// Splits `line` at the commas outside quotes. A field that starts with `"` is quoted:
    /// `""` inside it is one `"`, and text after its closing quote joins it (as the csv
    /// crate reads it); an unquoted field keeps its quotes as they are.
    fn split(&mut self, line: &str) -> Result<(), &'static str> {
        self.text.clear();
        self.ranges.clear();
        let mut rest = line;
        loop {
            let start = self.text.len();
            if let Some(quoted) = rest.strip_prefix('"') {
                let mut inner = quoted;
                loop {
                    let at = inner
                        .find('"')
                        .ok_or("a quoted field is not closed on its line")?;
                    self.text.push_str(&inner[..at]);
                    inner = &inner[at + 1..];
                    match inner.strip_prefix('"') {
                        Some(after) => {
                            self.text.push('"');
                            inner = after;
                        }
                        None => break,
                    }
                }
                rest = inner;
            }
            let end = rest.find(',').unwrap_or(rest.len());
            self.text.push_str(&rest[..end]);
            let field = &self.text[start..];
            let leading = field.len() - field.trim_start().len();
            let trimmed = field.trim().len();
            self.ranges
                .push((start + leading, start + leading + trimmed));
            if end == rest.len() {
                return Ok(());
            }
            rest = &rest[end + 1..];
        }
    }
}

/// What one batch writes: the input columns, then the outputs and the error.
struct Batch<'a> {
    spec: &'a BatchSpec<'a>,
    headers: &'a [String],
    /// Where each needed column is in a row, and each optional one (if there).
    index: Vec<usize>,
    optional: Vec<Option<usize>>,
    json: bool,
}

/// One row's values, reused from row to row.
struct RowValues {
    inputs: Vec<f64>,
    optional: Vec<Option<f64>>,
    outputs: Vec<f64>,
}

/// What a row gives: its output values, or its error.
type RowResult<'r> = Result<&'r [f64], String>;

impl Batch<'_> {
    /// Reads every line after the header and writes its row, in order.
    fn stream<R: BufRead>(
        &self,
        lines: &mut Lines<R>,
        writer: &mut dyn Write,
    ) -> Result<BatchCounts, Failure> {
        if self.json {
            return self.stream_json(lines, writer);
        }
        let mut csv = csv::Writer::from_writer(writer);
        let output = |err: csv::Error| Failure::Output(err.into());
        let mut header: Vec<&str> = self.headers.iter().map(String::as_str).collect();
        header.extend(self.spec.output_columns);
        header.push("error");
        csv.write_record(&header).map_err(output)?;
        let counts = self.each_row(lines, |fields, result| {
            self.write_csv(&mut csv, fields, &result).map_err(output)
        })?;
        csv.flush().map_err(Failure::Output)?;
        Ok(counts)
    }

    /// [`Batch::stream`] as a JSON array of one object per row, written row by row in the
    /// layout `serde_json::to_string_pretty` gives the whole array.
    fn stream_json<R: BufRead>(
        &self,
        lines: &mut Lines<R>,
        writer: &mut dyn Write,
    ) -> Result<BatchCounts, Failure> {
        writer.write_all(b"[").map_err(Failure::Output)?;
        let mut first = true;
        let counts = self.each_row(lines, |fields, result| {
            let object = self.json_row(fields, &result);
            let text =
                serde_json::to_string_pretty(&object).map_err(|err| Failure::Output(err.into()))?;
            let separator = if first { "\n  " } else { ",\n  " };
            first = false;
            writer
                .write_all(separator.as_bytes())
                .and_then(|()| writer.write_all(text.replace('\n', "\n  ").as_bytes()))
                .map_err(Failure::Output)
        })?;
        let end = if counts.rows == 0 { "]\n" } else { "\n]\n" };
        writer.write_all(end.as_bytes()).map_err(Failure::Output)?;
        Ok(counts)
    }

    /// Calls `write` with each line's fields and result, in order; the counts.
    fn each_row<R: BufRead>(
        &self,
        lines: &mut Lines<R>,
        mut write: impl FnMut(&Fields, RowResult) -> Result<(), Failure>,
    ) -> Result<BatchCounts, Failure> {
        let mut counts = BatchCounts::default();
        let mut fields = Fields::default();
        let mut values = RowValues {
            inputs: vec![0.0; self.index.len()],
            optional: vec![None; self.optional.len()],
            outputs: vec![0.0; self.spec.output_columns.len()],
        };
        loop {
            let number = lines.number + 1;
            let Some(line) = lines.next_line().map_err(Failure::Input)? else {
                return Ok(counts);
            };
            let result = self.row(line, number, &mut fields, &mut values);
            counts.rows += 1;
            counts.failed += usize::from(result.is_err());
            write(&fields, result.map(|()| values.outputs.as_slice()))?;
        }
    }

    /// The result of one line (its fields left in `fields`; none when the line is not
    /// text).
    fn row(
        &self,
        line: Line,
        number: u64,
        fields: &mut Fields,
        values: &mut RowValues,
    ) -> Result<(), String> {
        fields.text.clear();
        fields.ranges.clear();
        let bytes = match line {
            Line::TooLong { bytes } => {
                return Err(format!(
                    "line {number} is {bytes} bytes long; accepted: lines of at most {} ({} \
                     bytes)",
                    size_words(CSV_LINE_CAP as u64),
                    CSV_LINE_CAP
                ))
            }
            Line::Text(bytes) => bytes,
        };
        let text = std::str::from_utf8(bytes).map_err(|err| {
            format!(
                "line {number} is not UTF-8 text (invalid byte at offset {})",
                err.valid_up_to()
            )
        })?;
        if text.trim().is_empty() {
            return Err(format!(
                "line {number} is blank; accepted: one row per line, with the header's {} \
                 columns",
                self.headers.len()
            ));
        }
        fields
            .split(text)
            .map_err(|why| format!("line {number}: {why}"))?;
        if fields.len() > self.headers.len() {
            return Err(format!(
                "line {number} has {} fields, the header {}; accepted: at most one field per \
                 column",
                fields.len(),
                self.headers.len()
            ));
        }
        let number_in = |column: usize, name: &str| -> Result<Option<f64>, String> {
            let text = self.cell(fields, column);
            if text.is_empty() {
                return Ok(None);
            }
            text.parse::<f64>()
                .ok()
                .filter(|number| number.is_finite())
                .map(Some)
                .ok_or_else(|| {
                    format!(
                        "line {number}: {name} = '{}' is not a finite number",
                        excerpt(text, EXCERPT_CHARS)
                    )
                })
        };
        for ((value, &column), name) in values
            .inputs
            .iter_mut()
            .zip(&self.index)
            .zip(self.spec.input_columns)
        {
            if column >= fields.len() {
                return Err(format!("line {number}: column '{name}' is missing"));
            }
            *value = number_in(column, name)?
                .ok_or_else(|| format!("line {number}: {name} = '' is not a finite number"))?;
        }
        for ((value, column), name) in values
            .optional
            .iter_mut()
            .zip(&self.optional)
            .zip(self.spec.optional_columns)
        {
            *value = match column {
                Some(column) => number_in(*column, name)?,
                None => None,
            };
        }
        // Every error cell names its line, the computation's as the parser's.
        (self.spec.convert)(&values.inputs, &values.optional, &mut values.outputs)
            .map_err(|why| format!("line {number}: {why}"))
    }

    /// The input cells of a row: its fields, padded or cut to the header's columns.
    fn cell<'f>(&self, fields: &'f Fields, column: usize) -> &'f str {
        if column < fields.len() {
            fields.get(column)
        } else {
            ""
        }
    }

    fn write_csv<W: Write>(
        &self,
        csv: &mut csv::Writer<W>,
        fields: &Fields,
        result: &RowResult,
    ) -> csv::Result<()> {
        for column in 0..self.headers.len() {
            csv.write_field(self.cell(fields, column))?;
        }
        let mut number = String::new();
        match result {
            Ok(values) => {
                for value in values.iter() {
                    number.clear();
                    let _ = write!(number, "{value:.9}");
                    csv.write_field(&number)?;
                }
                csv.write_field("")?;
            }
            Err(message) => {
                for _ in self.spec.output_columns {
                    csv.write_field("")?;
                }
                csv.write_field(message)?;
            }
        }
        csv.write_record(None::<&[u8]>)
    }

    fn json_row(&self, fields: &Fields, result: &RowResult) -> serde_json::Value {
        let mut object = serde_json::Map::new();
        for (column, name) in self.headers.iter().enumerate() {
            object.insert(name.clone(), self.cell(fields, column).into());
        }
        match result {
            Ok(values) => {
                for (name, value) in self.spec.output_columns.iter().zip(values.iter()) {
                    object.insert(name.to_string(), serde_json::json!(value));
                }
                object.insert("error".into(), serde_json::Value::Null);
            }
            Err(message) => {
                object.insert("error".into(), serde_json::json!(message));
            }
        }
        serde_json::Value::Object(object)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(line: &str) -> Result<Vec<String>, &'static str> {
        let mut fields = Fields::default();
        fields.split(line)?;
        Ok((0..fields.len())
            .map(|i| fields.get(i).to_string())
            .collect())
    }

    #[test]
    fn fields_split_as_csv_reads_them() {
        assert_eq!(split("a, b ,c").unwrap(), ["a", "b", "c"]);
        assert_eq!(
            split("\"x, y\",\"say \"\"hi\"\"\"").unwrap(),
            ["x, y", "say \"hi\""]
        );
        assert_eq!(split("a,").unwrap(), ["a", ""]);
        assert_eq!(split("").unwrap(), [""]);
        assert_eq!(split("\"a\"b,c").unwrap(), ["ab", "c"]);
        assert_eq!(split("a\"b").unwrap(), ["a\"b"]);
        assert!(split("\"open, field").is_err());
    }

    #[test]
    fn lines_over_the_cap_are_skipped_with_their_length() {
        let text = format!("ab\r\n{}\ncd\n\n{}", "x".repeat(20), "y".repeat(30));
        let mut lines = Lines::new(text.as_bytes(), 8);
        let mut seen = Vec::new();
        while let Some(line) = lines.next_line().unwrap() {
            seen.push(match line {
                Line::Text(bytes) => String::from_utf8(bytes.to_vec()).unwrap(),
                Line::TooLong { bytes } => format!("<{bytes}>"),
            });
        }
        assert_eq!(seen, ["ab", "<20>", "cd", "", "<30>"]);
        assert_eq!(lines.number, 5);
    }
}
