//! Batch IK/FK over CSV: one output row per input row, in order. A failing row fills the
//! `error` column and the batch goes on; the exit code says whether any row failed.

use std::io::{Read, Write};
use std::path::Path;

use crate::{write_atomic, Error};

/// One batch conversion: which columns it reads, which it adds, and the function per row.
pub struct BatchSpec<'a> {
    pub input_columns: [&'static str; 3],
    pub output_columns: [&'static str; 3],
    pub convert: &'a dyn Fn([f64; 3]) -> Result<[f64; 3], String>,
}

struct Row {
    fields: Vec<String>,
    result: Result<[f64; 3], String>,
}

/// How many rows a batch read, and how many of them failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BatchCounts {
    pub rows: usize,
    pub failed: usize,
}

/// Converts the CSV `input` ('-' = stdin) row by row into `output` ('-' or none = stdout).
pub fn run_batch(
    spec: &BatchSpec,
    input: &Path,
    output: Option<&Path>,
    json: bool,
) -> Result<BatchCounts, Error> {
    let origin = input.display().to_string();
    let text = read_input(input)?;
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers: Vec<String> = reader
        .headers()
        .map_err(|err| Error::input(&origin, err))?
        .iter()
        .map(str::to_string)
        .collect();
    let index = column_indices(&headers, spec.input_columns)
        .map_err(|message| Error::input(&origin, message))?;
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|err| Error::input(&origin, err))?;
        let fields: Vec<String> = record.iter().map(str::to_string).collect();
        let result = parse_row(&fields, &index, spec.input_columns)
            .map_err(|message| format!("row {}: {message}", line + 1))
            .and_then(|values| (spec.convert)(values));
        rows.push(Row { fields, result });
    }
    let failed = rows.iter().filter(|row| row.result.is_err()).count();
    let body = if json {
        render_json(&headers, spec, &rows)
    } else {
        render_csv(&headers, spec, &rows)
    };
    match output {
        Some(path) if path != Path::new("-") => {
            write_atomic(path, |writer| writer.write_all(body.as_bytes()))?
        }
        _ => std::io::stdout()
            .write_all(body.as_bytes())
            .map_err(|err| Error::io("stdout", err))?,
    }
    Ok(BatchCounts {
        rows: rows.len(),
        failed,
    })
}

fn read_input(input: &Path) -> Result<String, Error> {
    let mut text = String::new();
    if input == Path::new("-") {
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|err| Error::io("stdin", err))?;
    } else {
        text = std::fs::read_to_string(input).map_err(|err| Error::io(input.display(), err))?;
    }
    Ok(text)
}

fn column_indices(headers: &[String], wanted: [&str; 3]) -> Result<[usize; 3], String> {
    let mut index = [0; 3];
    for (slot, name) in index.iter_mut().zip(wanted) {
        *slot = headers
            .iter()
            .position(|header| header.eq_ignore_ascii_case(name))
            .ok_or_else(|| {
                format!(
                    "the header has no column '{name}' (expected columns {}; found {})",
                    wanted.join(","),
                    headers.join(",")
                )
            })?;
    }
    Ok(index)
}

fn parse_row(fields: &[String], index: &[usize; 3], names: [&str; 3]) -> Result<[f64; 3], String> {
    let mut values = [0.0; 3];
    for ((value, &column), name) in values.iter_mut().zip(index).zip(names) {
        let text = fields
            .get(column)
            .ok_or_else(|| format!("column '{name}' is missing"))?;
        *value = text
            .parse::<f64>()
            .ok()
            .filter(|number| number.is_finite())
            .ok_or_else(|| format!("{name} = '{text}' is not a finite number"))?;
    }
    Ok(values)
}

fn render_csv(headers: &[String], spec: &BatchSpec, rows: &[Row]) -> String {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = headers.to_vec();
    header.extend(spec.output_columns.iter().map(|name| name.to_string()));
    header.push("error".into());
    writer.write_record(&header).expect("writing to memory");
    for row in rows {
        let mut record = row.fields.clone();
        record.resize(headers.len(), String::new());
        match &row.result {
            Ok(values) => {
                record.extend(values.iter().map(|value| format!("{value:.9}")));
                record.push(String::new());
            }
            Err(message) => {
                record.extend(std::iter::repeat_n(String::new(), 3));
                record.push(message.clone());
            }
        }
        writer.write_record(&record).expect("writing to memory");
    }
    String::from_utf8(writer.into_inner().expect("writing to memory")).expect("CSV of UTF-8 fields")
}

fn render_json(headers: &[String], spec: &BatchSpec, rows: &[Row]) -> String {
    let objects: Vec<serde_json::Value> = rows
        .iter()
        .map(|row| {
            let mut object = serde_json::Map::new();
            for (name, value) in headers.iter().zip(&row.fields) {
                object.insert(name.clone(), serde_json::Value::String(value.clone()));
            }
            match &row.result {
                Ok(values) => {
                    for (name, value) in spec.output_columns.iter().zip(values) {
                        object.insert(name.to_string(), serde_json::json!(value));
                    }
                    object.insert("error".into(), serde_json::Value::Null);
                }
                Err(message) => {
                    object.insert("error".into(), serde_json::json!(message));
                }
            }
            serde_json::Value::Object(object)
        })
        .collect();
    let mut text = serde_json::to_string_pretty(&objects).expect("JSON of plain values");
    text.push('\n');
    text
}
