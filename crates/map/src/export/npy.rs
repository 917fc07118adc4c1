//! NumPy .npy files, format version 1.0: magic `\x93NUMPY`, version bytes 1 0, a u16 LE
//! header length, then a Python dict literal padded with spaces and ending in `\n` so the
//! data starts on a 64-byte boundary, then the raw little-endian samples in C order.

use std::io::Write;
use std::path::Path;

use super::{check_length, ArrayData, OwnedArray, ScalarKind};
use crate::write_atomic;
use crate::Error;

const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// NumPy's ARRAY_ALIGN: magic + version + length + header is a multiple of this.
const ALIGN: usize = 64;
/// Magic (6) + version (2) + u16 header length (2).
const PREAMBLE_V1: usize = 10;

/// An array read from a .npy file.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    /// The shape as stored, C order; ours are (nz, ny, nx).
    pub shape: Vec<usize>,
    /// The `descr` as stored: `|u1`, `<u2` or `<f4`.
    pub dtype: String,
    pub data: OwnedArray,
}

/// Writes a 3-D map as `.npy` with shape (nz, ny, nx), so `a[z, y, x]` is sample (x, y, z).
pub fn write_npy(path: &Path, dims: [usize; 3], data: &ArrayData) -> Result<(), Error> {
    let origin = path.display().to_string();
    check_length(&origin, "data", dims, data)?;
    let [nx, ny, nz] = dims;
    let preamble = npy_preamble(data.npy_descr(), &[nz, ny, nx]);
    write_atomic(path, |writer: &mut dyn Write| {
        writer.write_all(&preamble)?;
        data.write_le(writer)
    })
    .map_err(Error::from)
}

/// Magic, version 1.0, header length and the padded header dict for `descr` and `shape`.
pub(super) fn npy_preamble(descr: &str, shape: &[usize]) -> Vec<u8> {
    let shape_text = match shape {
        [single] => format!("({single},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    };
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_text}, }}");
    // The header ends in '\n'; pad with spaces before it up to the alignment.
    let unpadded = PREAMBLE_V1 + header.len() + 1;
    let padding = (ALIGN - unpadded % ALIGN) % ALIGN;
    header.extend(std::iter::repeat_n(' ', padding));
    header.push('\n');
    let header_len =
        u16::try_from(header.len()).expect("a 3-D header is far shorter than 65535 bytes");
    let mut preamble = Vec::with_capacity(PREAMBLE_V1 + header.len());
    preamble.extend_from_slice(MAGIC);
    preamble.extend_from_slice(&[1, 0]);
    preamble.extend_from_slice(&header_len.to_le_bytes());
    preamble.extend_from_slice(header.as_bytes());
    preamble
}

/// Reads a .npy file of dtype `|u1`, `<u2` or `<f4` in C order (versions 1.0, 2.0 and 3.0).
pub fn read_npy(path: &Path) -> Result<NpyArray, Error> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|err| Error::io(&origin, err))?;
    let bad = |message: String| Error::input(&origin, message);
    if bytes.len() < PREAMBLE_V1 || &bytes[..6] != MAGIC {
        return Err(bad("not a NumPy .npy file (no \\x93NUMPY magic)".into()));
    }
    let (header_start, header_len) = match bytes[6] {
        1 => (10, usize::from(u16::from_le_bytes([bytes[8], bytes[9]]))),
        2 | 3 if bytes.len() >= 12 => {
            let len = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (
                12,
                usize::try_from(len).map_err(|_| bad("header too long".into()))?,
            )
        }
        major => {
            return Err(bad(format!(
                "unsupported .npy version {major}.{} (known: 1.0, 2.0, 3.0)",
                bytes[7]
            )))
        }
    };
    let data_start = header_start + header_len;
    let header = bytes
        .get(header_start..data_start)
        .and_then(|raw| std::str::from_utf8(raw).ok())
        .ok_or_else(|| bad("truncated or non-text .npy header".into()))?;
    let fields = parse_header(header).map_err(|message| bad(format!("header: {message}")))?;
    if fields.fortran_order {
        return Err(bad(
            "fortran_order True is not supported (write C order)".into()
        ));
    }
    let kind = ScalarKind::ALL
        .into_iter()
        .find(|kind| {
            kind.npy_descr() == fields.descr || (*kind == ScalarKind::U8 && fields.descr == "<u1")
        })
        .ok_or_else(|| {
            bad(format!(
                "dtype '{}' is not supported (known: |u1, <u2, <f4)",
                fields.descr
            ))
        })?;
    let count = fields
        .shape
        .iter()
        .try_fold(1usize, |acc, &dim| acc.checked_mul(dim))
        .and_then(|count| count.checked_mul(kind.size_bytes()))
        .ok_or_else(|| bad(format!("shape {:?} overflows usize", fields.shape)))?;
    let payload = &bytes[data_start..];
    if payload.len() != count {
        return Err(bad(format!(
            "shape {:?} of {} needs {count} data bytes, the file holds {}",
            fields.shape,
            fields.descr,
            payload.len()
        )));
    }
    Ok(NpyArray {
        shape: fields.shape,
        dtype: fields.descr,
        data: kind.decode_le(payload),
    })
}

struct HeaderFields {
    descr: String,
    fortran_order: bool,
    shape: Vec<usize>,
}

enum PyValue {
    Str(String),
    Bool(bool),
    Tuple(Vec<usize>),
}

/// Parses the header dict: keys are strings; values a string, True/False or a tuple of ints.
fn parse_header(text: &str) -> Result<HeaderFields, String> {
    let mut cursor = Cursor {
        text: text.as_bytes(),
        pos: 0,
    };
    let (mut descr, mut fortran_order, mut shape) = (None, None, None);
    cursor.expect(b'{')?;
    loop {
        if cursor.eat(b'}') {
            break;
        }
        let key = cursor.string()?;
        cursor.expect(b':')?;
        match (key.as_str(), cursor.value()?) {
            ("descr", PyValue::Str(value)) => descr = Some(value),
            ("fortran_order", PyValue::Bool(value)) => fortran_order = Some(value),
            ("shape", PyValue::Tuple(value)) => shape = Some(value),
            (other, _) => return Err(format!("unexpected key or value type for '{other}'")),
        }
        if !cursor.eat(b',') {
            cursor.expect(b'}')?;
            break;
        }
    }
    cursor.skip_whitespace();
    if cursor.pos != cursor.text.len() {
        return Err("text after the closing '}'".into());
    }
    Ok(HeaderFields {
        descr: descr.ok_or("missing 'descr'")?,
        fortran_order: fortran_order.ok_or("missing 'fortran_order'")?,
        shape: shape.ok_or("missing 'shape'")?,
    })
}

struct Cursor<'a> {
    text: &'a [u8],
    pos: usize,
}

impl Cursor<'_> {
    fn skip_whitespace(&mut self) {
        while self.text.get(self.pos).is_some_and(u8::is_ascii_whitespace) {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_whitespace();
        self.text.get(self.pos).copied()
    }

    fn eat(&mut self, byte: u8) -> bool {
        let found = self.peek() == Some(byte);
        if found {
            self.pos += 1;
        }
        found
    }

    fn expect(&mut self, byte: u8) -> Result<(), String> {
        if self.eat(byte) {
            Ok(())
        } else {
            Err(format!(
                "expected '{}' at byte {}",
                char::from(byte),
                self.pos
            ))
        }
    }

    fn string(&mut self) -> Result<String, String> {
        let quote = match self.peek() {
            Some(quote @ (b'\'' | b'"')) => quote,
            _ => return Err(format!("expected a quoted string at byte {}", self.pos)),
        };
        let start = self.pos + 1;
        let length = self.text[start..]
            .iter()
            .position(|&byte| byte == quote)
            .ok_or("unterminated string")?;
        self.pos = start + length + 1;
        String::from_utf8(self.text[start..start + length].to_vec())
            .map_err(|_| "string is not UTF-8".into())
    }

    fn word(&mut self) -> &[u8] {
        self.skip_whitespace();
        let start = self.pos;
        while self
            .text
            .get(self.pos)
            .is_some_and(u8::is_ascii_alphanumeric)
        {
            self.pos += 1;
        }
        &self.text[start..self.pos]
    }

    fn value(&mut self) -> Result<PyValue, String> {
        match self.peek() {
            Some(b'\'' | b'"') => self.string().map(PyValue::Str),
            Some(b'(') => {
                self.pos += 1;
                let mut items = Vec::new();
                while !self.eat(b')') {
                    let digits = self.word();
                    // Python 2 wrote long ints as "3L".
                    let digits = digits.strip_suffix(b"L").unwrap_or(digits);
                    let item = std::str::from_utf8(digits)
                        .ok()
                        .and_then(|text| text.parse::<usize>().ok())
                        .ok_or_else(|| format!("bad shape entry at byte {}", self.pos))?;
                    items.push(item);
                    if !self.eat(b',') {
                        self.expect(b')')?;
                        break;
                    }
                }
                Ok(PyValue::Tuple(items))
            }
            _ => match self.word() {
                b"True" => Ok(PyValue::Bool(true)),
                b"False" => Ok(PyValue::Bool(false)),
                _ => Err(format!("unexpected value at byte {}", self.pos)),
            },
        }
    }
}
