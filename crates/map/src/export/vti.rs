//! VTK XML ImageData (.vti), the format ParaView opens as a uniform grid: one XML header
//! naming the point arrays, then one `<AppendedData encoding="raw">` section holding, after
//! a `_`, each array as a UInt64 LE byte count followed by its little-endian samples. Each
//! `DataArray offset` counts bytes from the first byte after the `_`.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use super::{check_length, sample_count, GridFrame, NamedArray, OwnedArray, ScalarKind};
use crate::write_atomic;
use crate::Error;

/// Size of the byte-count header before each appended block (header_type="UInt64").
pub(super) const BLOCK_HEADER: usize = 8;
/// What follows the last appended block.
pub(super) const TRAILER: &[u8] = b"\n  </AppendedData>\n</VTKFile>\n";

/// Writes a uniform grid with `arrays` as point data; the first array is the active scalars.
pub fn write_vti(path: &Path, frame: &GridFrame, arrays: &[NamedArray]) -> Result<(), Error> {
    let origin = path.display().to_string();
    check_frame(&origin, frame)?;
    if arrays.is_empty() {
        return Err(Error::input(&origin, "no arrays to write"));
    }
    for (index, array) in arrays.iter().enumerate() {
        check_name(&origin, array.name)?;
        if arrays[..index].iter().any(|other| other.name == array.name) {
            return Err(Error::input(
                &origin,
                format!("array name '{}' is used twice", array.name),
            ));
        }
        check_length(&origin, array.name, frame.dims, &array.data)?;
    }
    let columns: Vec<(&str, ScalarKind)> = arrays
        .iter()
        .map(|array| (array.name, array.data.kind()))
        .collect();
    let header = xml_header(frame, &columns, arrays[0].data.len());
    write_atomic(path, |writer: &mut dyn Write| {
        writer.write_all(header.as_bytes())?;
        for array in arrays {
            let byte_count = array.data.size_bytes() as u64;
            writer.write_all(&byte_count.to_le_bytes())?;
            array.data.write_le(writer)?;
        }
        writer.write_all(TRAILER)
    })
    .map_err(Error::from)
}

fn check_frame(origin: &str, frame: &GridFrame) -> Result<(), Error> {
    sample_count(origin, frame.dims)?;
    if let Some(value) = frame.origin.iter().find(|value| !value.is_finite()) {
        return Err(Error::input(
            origin,
            format!("grid origin {value} mm is not finite"),
        ));
    }
    if let Some(value) = frame
        .spacing
        .iter()
        .find(|value| !(value.is_finite() && **value > 0.0))
    {
        return Err(Error::input(
            origin,
            format!("grid spacing {value} mm must be finite and > 0"),
        ));
    }
    Ok(())
}

/// Names go into XML attributes unescaped, so refuse anything that would need escaping.
fn check_name(origin: &str, name: &str) -> Result<(), Error> {
    let bad = name
        .chars()
        .find(|c| matches!(c, '<' | '>' | '&' | '"' | '\'') || c.is_control());
    let problem = if name.is_empty() {
        Some("is empty".to_string())
    } else if name.trim() != name {
        Some("starts or ends with whitespace".to_string())
    } else {
        bad.map(|c| format!("contains {c:?}, which XML attributes cannot hold unescaped"))
    };
    match problem {
        Some(problem) => Err(Error::input(
            origin,
            format!("array name {name:?} {problem}; use letters, digits, '_', '-', '.', spaces"),
        )),
        None => Ok(()),
    }
}

/// Everything up to and including the `_` that opens the appended data, for `columns`
/// (name and type) of `samples` samples each.
pub(super) fn xml_header(
    frame: &GridFrame,
    columns: &[(&str, ScalarKind)],
    samples: usize,
) -> String {
    let [nx, ny, nz] = frame.dims;
    let extent = format!("0 {} 0 {} 0 {}", nx - 1, ny - 1, nz - 1);
    let triple = |v: [f64; 3]| format!("{} {} {}", v[0], v[1], v[2]);
    let mut xml = String::new();
    write!(
        xml,
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n  \
         <ImageData WholeExtent=\"{extent}\" Origin=\"{}\" Spacing=\"{}\">\n    \
         <Piece Extent=\"{extent}\">\n      \
         <PointData Scalars=\"{}\">\n",
        triple(frame.origin),
        triple(frame.spacing),
        columns[0].0,
    )
    .expect("writing to a String");
    let mut offset = 0usize;
    for &(name, kind) in columns {
        writeln!(
            xml,
            "        <DataArray type=\"{}\" Name=\"{name}\" NumberOfComponents=\"1\" \
             format=\"appended\" offset=\"{offset}\"/>",
            kind.vtk_type(),
        )
        .expect("writing to a String");
        offset += BLOCK_HEADER + samples * kind.size_bytes();
    }
    xml.push_str(
        "      </PointData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _",
    );
    xml
}

/// Reads a .vti written by [`write_vti`]: one piece, raw appended point arrays, no compression.
pub fn read_vti(path: &Path) -> Result<(GridFrame, Vec<(String, OwnedArray)>), Error> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|err| Error::io(&origin, err))?;
    let bad = |message: String| Error::input(&origin, message);
    let marker = b"<AppendedData";
    let tag_start = find(&bytes, marker, 0).ok_or_else(|| bad("no <AppendedData>".into()))?;
    let tag_end = find(&bytes, b">", tag_start).ok_or_else(|| bad("unclosed tag".into()))?;
    let mut data_start = tag_end + 1;
    while bytes.get(data_start).is_some_and(u8::is_ascii_whitespace) {
        data_start += 1;
    }
    if bytes.get(data_start) != Some(&b'_') {
        return Err(bad("appended data does not start with '_'".into()));
    }
    data_start += 1;
    let header = std::str::from_utf8(&bytes[..=tag_end])
        .map_err(|_| bad("the XML header is not UTF-8".into()))?;
    let tags = scan_tags(header).map_err(|message| bad(format!("XML header: {message}")))?;

    let attr = |tag: &Tag, key: &str| -> Result<String, Error> {
        tag.attr(key)
            .map(str::to_owned)
            .ok_or_else(|| bad(format!("<{}> has no {key}", tag.name)))
    };
    let first = |name: &str| {
        tags.iter()
            .find(|tag| tag.name == name && !tag.closing)
            .ok_or_else(|| bad(format!("no <{name}> element")))
    };
    let file = first("VTKFile")?;
    for (key, want) in [("type", "ImageData"), ("byte_order", "LittleEndian")] {
        if attr(file, key)? != want {
            return Err(bad(format!("VTKFile {key} is not {want}")));
        }
    }
    let block_header = match file.attr("header_type").unwrap_or("UInt32") {
        "UInt64" => 8,
        "UInt32" => 4,
        other => return Err(bad(format!("unknown header_type {other}"))),
    };
    if file.attr("compressor").is_some() {
        return Err(bad("compressed .vti files are not supported".into()));
    }
    if attr(first("AppendedData")?, "encoding")? != "raw" {
        return Err(bad("AppendedData encoding is not raw".into()));
    }
    let image = first("ImageData")?;
    let whole_extent = attr(image, "WholeExtent")?;
    let extent: Vec<usize> = numbers(&whole_extent).map_err(bad)?;
    let piece_extent = attr(first("Piece")?, "Extent")?;
    if extent.len() != 6 || numbers::<usize>(&piece_extent).map_err(bad)? != extent {
        return Err(bad(format!(
            "need one piece covering WholeExtent, got '{whole_extent}' / '{piece_extent}'"
        )));
    }
    if extent
        .chunks(2)
        .any(|pair| pair[0] != 0 || pair[1] < pair[0])
    {
        return Err(bad(format!("WholeExtent '{whole_extent}' must start at 0")));
    }
    let triple = |key: &str| -> Result<[f64; 3], Error> {
        let values: Vec<f64> = numbers(&attr(image, key)?).map_err(bad)?;
        <[f64; 3]>::try_from(values).map_err(|_| bad(format!("{key} needs 3 numbers")))
    };
    let frame = GridFrame {
        dims: [extent[1] + 1, extent[3] + 1, extent[5] + 1],
        origin: triple("Origin")?,
        spacing: triple("Spacing")?,
    };
    let count = sample_count(&origin, frame.dims)?;

    let mut arrays = Vec::new();
    let mut in_point_data = false;
    for tag in &tags {
        match (tag.name.as_str(), tag.closing) {
            ("PointData", closing) => in_point_data = !closing && !tag.empty,
            ("DataArray", false) if in_point_data => {
                let name = attr(tag, "Name")?;
                let type_name = attr(tag, "type")?;
                let kind = ScalarKind::ALL
                    .into_iter()
                    .find(|kind| kind.vtk_type() == type_name)
                    .ok_or_else(|| bad(format!("array '{name}': unsupported type {type_name}")))?;
                if attr(tag, "format")? != "appended"
                    || tag.attr("NumberOfComponents").is_some_and(|n| n != "1")
                {
                    return Err(bad(format!("array '{name}': need appended scalars")));
                }
                let offset: usize = attr(tag, "offset")?
                    .parse()
                    .map_err(|_| bad(format!("array '{name}': bad offset")))?;
                let size = count * kind.size_bytes();
                let block = data_start
                    .checked_add(offset)
                    .and_then(|start| bytes.get(start..start.checked_add(block_header + size)?))
                    .ok_or_else(|| bad(format!("array '{name}': data runs past the file end")))?;
                let mut stored = [0u8; 8];
                stored[..block_header].copy_from_slice(&block[..block_header]);
                let stored = u64::from_le_bytes(stored);
                if stored != size as u64 {
                    return Err(bad(format!(
                        "array '{name}': block holds {stored} bytes, {count} samples need {size}"
                    )));
                }
                arrays.push((name, kind.decode_le(&block[block_header..])));
            }
            ("DataArray", false) => {
                return Err(bad("only PointData arrays are supported".into()));
            }
            _ => {}
        }
    }
    Ok((frame, arrays))
}

fn find(haystack: &[u8], needle: &[u8], from: usize) -> Option<usize> {
    haystack
        .get(from..)?
        .windows(needle.len())
        .position(|window| window == needle)
        .map(|position| from + position)
}

fn numbers<T: std::str::FromStr>(text: &str) -> Result<Vec<T>, String> {
    text.split_whitespace()
        .map(|word| {
            word.parse()
                .map_err(|_| format!("'{text}' is not a list of numbers"))
        })
        .collect()
}

struct Tag {
    name: String,
    closing: bool,
    /// `<Name .../>`: opens and closes at once.
    empty: bool,
    attrs: Vec<(String, String)>,
}

impl Tag {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(name, _)| name == key)
            .map(|(_, value)| value.as_str())
    }
}

/// The elements of an XML header in document order (declarations and comments skipped).
fn scan_tags(text: &str) -> Result<Vec<Tag>, String> {
    let mut tags = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('<') {
        rest = &rest[open + 1..];
        let (terminator, skip) = match rest.as_bytes().first() {
            Some(b'?') => ("?>", true),
            Some(b'!') => ("-->", true),
            _ => (">", false),
        };
        let close = rest.find(terminator).ok_or("unclosed tag")?;
        let body = &rest[..close];
        rest = &rest[close + terminator.len()..];
        if skip {
            continue;
        }
        let closing = body.starts_with('/');
        let empty = body.ends_with('/');
        let body = body.trim_start_matches('/').trim_end_matches('/');
        let (name, mut attrs_text) = body.split_once(char::is_whitespace).unwrap_or((body, ""));
        let mut attrs = Vec::new();
        loop {
            attrs_text = attrs_text.trim_start();
            if attrs_text.is_empty() {
                break;
            }
            let (key, after) = attrs_text.split_once('=').ok_or("attribute without '='")?;
            let after = after.trim_start();
            let quote = after.chars().next().filter(|c| matches!(c, '"' | '\''));
            let quote = quote.ok_or("unquoted attribute value")?;
            let value_end = after[1..].find(quote).ok_or("unterminated attribute")?;
            attrs.push((key.trim().to_owned(), after[1..=value_end].to_owned()));
            attrs_text = &after[value_end + 2..];
        }
        tags.push(Tag {
            name: name.to_owned(),
            closing,
            empty,
            attrs,
        });
    }
    Ok(tags)
}
