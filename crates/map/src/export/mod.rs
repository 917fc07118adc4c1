//! Map exports: NumPy (.npy) and VTK XML ImageData (.vti).
//!
//! Every array is one scalar per grid sample, x fastest, then y, then z
//! (index = x + nx·(y + ny·z)), so the NumPy shape is (nz, ny, nx) in C order and the VTK
//! point order is VTK's own. Writers stream the samples straight from the caller's slice
//! (a bytemuck cast on little-endian hosts) and write every file atomically
//! ([`crate::write_atomic`]); readers exist for round-trip tests and scripts.

mod npy;
mod streamed;
mod vti;

use std::io::Write;

use crate::Error;

pub use npy::{read_npy, write_npy, NpyArray};
pub use streamed::ArrayFiles;
pub use vti::{read_vti, write_vti};

/// A borrowed 3-D array of one scalar per grid sample, x fastest (index = x + nx·(y + ny·z)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArrayData<'a> {
    U8(&'a [u8]),
    U16(&'a [u16]),
    U32(&'a [u32]),
    F32(&'a [f32]),
}

/// An array read back from a file, in the same sample order as [`ArrayData`]. Equality is
/// the files' equality: floats compare by their bits, so NaN (no value) equals NaN.
#[derive(Debug, Clone)]
pub enum OwnedArray {
    U8(Vec<u8>),
    U16(Vec<u16>),
    U32(Vec<u32>),
    F32(Vec<f32>),
}

impl PartialEq for OwnedArray {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (OwnedArray::U8(a), OwnedArray::U8(b)) => a == b,
            (OwnedArray::U16(a), OwnedArray::U16(b)) => a == b,
            (OwnedArray::U32(a), OwnedArray::U32(b)) => a == b,
            (OwnedArray::F32(a), OwnedArray::F32(b)) => {
                a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
            }
            _ => false,
        }
    }
}

/// A point array of a .vti file: its name (shown by ParaView) and its samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NamedArray<'a> {
    pub name: &'a str,
    pub data: ArrayData<'a>,
}

/// Where the samples of a map lie: sample (i, j, k) is at origin + (i, j, k) · spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridFrame {
    /// Samples along x, y, z (nx, ny, nz).
    pub dims: [usize; 3],
    /// Position of sample (0, 0, 0), mm.
    pub origin: [f64; 3],
    /// Distance between neighbouring samples along x, y, z, mm.
    pub spacing: [f64; 3],
}

/// The element types the exports know, with their NumPy and VTK names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ScalarKind {
    U8,
    U16,
    U32,
    F32,
}

impl ScalarKind {
    pub(crate) const ALL: [ScalarKind; 4] = [
        ScalarKind::U8,
        ScalarKind::U16,
        ScalarKind::U32,
        ScalarKind::F32,
    ];

    pub(crate) fn size_bytes(self) -> usize {
        match self {
            ScalarKind::U8 => 1,
            ScalarKind::U16 => 2,
            ScalarKind::U32 => 4,
            ScalarKind::F32 => 4,
        }
    }

    /// NumPy `descr` (little-endian; a byte has no order).
    pub(crate) fn npy_descr(self) -> &'static str {
        match self {
            ScalarKind::U8 => "|u1",
            ScalarKind::U16 => "<u2",
            ScalarKind::U32 => "<u4",
            ScalarKind::F32 => "<f4",
        }
    }

    /// VTK `DataArray type`.
    pub(crate) fn vtk_type(self) -> &'static str {
        match self {
            ScalarKind::U8 => "UInt8",
            ScalarKind::U16 => "UInt16",
            ScalarKind::U32 => "UInt32",
            ScalarKind::F32 => "Float32",
        }
    }

    /// Decodes little-endian `bytes` (a whole number of elements) into an owned array.
    pub(crate) fn decode_le(self, bytes: &[u8]) -> OwnedArray {
        match self {
            ScalarKind::U8 => OwnedArray::U8(bytes.to_vec()),
            ScalarKind::U16 => OwnedArray::U16(
                bytes
                    .chunks_exact(2)
                    .map(|pair| u16::from_le_bytes([pair[0], pair[1]]))
                    .collect(),
            ),
            ScalarKind::U32 => OwnedArray::U32(
                bytes
                    .chunks_exact(4)
                    .map(|quad| u32::from_le_bytes([quad[0], quad[1], quad[2], quad[3]]))
                    .collect(),
            ),
            ScalarKind::F32 => OwnedArray::F32(
                bytes
                    .chunks_exact(4)
                    .map(|quad| f32::from_le_bytes([quad[0], quad[1], quad[2], quad[3]]))
                    .collect(),
            ),
        }
    }
}

impl ArrayData<'_> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        match self {
            ArrayData::U8(values) => values.len(),
            ArrayData::U16(values) => values.len(),
            ArrayData::U32(values) => values.len(),
            ArrayData::F32(values) => values.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The NumPy dtype string this array is written with: `|u1`, `<u2` or `<f4`.
    pub fn npy_descr(&self) -> &'static str {
        self.kind().npy_descr()
    }

    /// The VTK type this array is written with: `UInt8`, `UInt16` or `Float32`.
    pub fn vtk_type(&self) -> &'static str {
        self.kind().vtk_type()
    }

    /// Size of the samples in bytes.
    pub fn size_bytes(&self) -> usize {
        self.len() * self.kind().size_bytes()
    }

    pub(crate) fn kind(&self) -> ScalarKind {
        match self {
            ArrayData::U8(_) => ScalarKind::U8,
            ArrayData::U16(_) => ScalarKind::U16,
            ArrayData::U32(_) => ScalarKind::U32,
            ArrayData::F32(_) => ScalarKind::F32,
        }
    }

    /// Writes the samples little-endian, without per-element formatting on little-endian hosts.
    pub(crate) fn write_le(&self, writer: &mut dyn Write) -> std::io::Result<()> {
        match self {
            ArrayData::U8(values) => writer.write_all(values),
            ArrayData::U16(values) => write_pod_le(writer, values, u16::to_le_bytes),
            ArrayData::U32(values) => write_pod_le(writer, values, u32::to_le_bytes),
            ArrayData::F32(values) => write_pod_le(writer, values, f32::to_le_bytes),
        }
    }
}

impl OwnedArray {
    /// A borrowed view, e.g. to write the array again or compare it with the original.
    pub fn view(&self) -> ArrayData<'_> {
        match self {
            OwnedArray::U8(values) => ArrayData::U8(values),
            OwnedArray::U16(values) => ArrayData::U16(values),
            OwnedArray::U32(values) => ArrayData::U32(values),
            OwnedArray::F32(values) => ArrayData::F32(values),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.view().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Writes `values` as little-endian bytes: one bytemuck cast where the host is little-endian,
/// otherwise byte-swapped through a bounded buffer.
fn write_pod_le<T: bytemuck::Pod, const N: usize>(
    writer: &mut dyn Write,
    values: &[T],
    to_le_bytes: fn(T) -> [u8; N],
) -> std::io::Result<()> {
    if cfg!(target_endian = "little") {
        return writer.write_all(bytemuck::cast_slice(values));
    }
    const CHUNK: usize = 16 * 1024;
    let mut buffer = Vec::with_capacity(CHUNK * N);
    for chunk in values.chunks(CHUNK) {
        buffer.clear();
        buffer.extend(chunk.iter().flat_map(|&value| to_le_bytes(value)));
        writer.write_all(&buffer)?;
    }
    Ok(())
}

/// nx·ny·nz, or an input error when a dimension is 0 or the product overflows.
pub(crate) fn sample_count(origin: &str, dims: [usize; 3]) -> Result<usize, Error> {
    let [nx, ny, nz] = dims;
    if dims.contains(&0) {
        return Err(Error::input(
            origin,
            format!("grid dims {nx}×{ny}×{nz} have a zero dimension; every axis needs ≥ 1 sample"),
        ));
    }
    nx.checked_mul(ny)
        .and_then(|count| count.checked_mul(nz))
        .ok_or_else(|| Error::input(origin, format!("grid dims {nx}×{ny}×{nz} overflow usize")))
}

/// Checks that `data` holds exactly one sample per grid point.
pub(crate) fn check_length(
    origin: &str,
    name: &str,
    dims: [usize; 3],
    data: &ArrayData,
) -> Result<(), Error> {
    let expected = sample_count(origin, dims)?;
    if data.len() != expected {
        let [nx, ny, nz] = dims;
        return Err(Error::input(
            origin,
            format!(
                "array '{name}' has {} samples but the grid {nx}×{ny}×{nz} needs {expected}",
                data.len()
            ),
        ));
    }
    Ok(())
}
