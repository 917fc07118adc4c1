//! A full map's exports written slab by slab: workspace.vti and one .npy per array, whose
//! layouts are fixed once their headers are (NumPy's samples follow its preamble; VTK's
//! appended data holds each array after its byte count, in order), so that each slab's
//! samples go to their place in every file as soon as the slab is in the arrays. The bytes
//! are those of [`super::write_npy`] and [`super::write_vti`] (tests/exports_streamed.rs
//! holds them to it); the files are temporaries until [`ArrayFiles::persist`] renames them.

use std::ops::Range;
use std::path::Path;
use std::sync::Mutex;

use rayon::prelude::*;

use super::npy::npy_preamble;
use super::vti::{xml_header, BLOCK_HEADER, TRAILER};
use super::{ArrayData, GridFrame, ScalarKind};
use crate::contract::{ArrayDecl, ArrayKind, ArraySource};
use crate::placed::PlacedFile;
use crate::{MapArrays, Progress, WriteError};

/// The export files of one full map, open and laid out, filled slab by slab.
pub struct ArrayFiles {
    decls: Vec<ArrayDecl>,
    /// One .npy per array, and where its samples start.
    npy: Vec<(PlacedFile, u64)>,
    vti: PlacedFile,
    /// Where each array's samples start in the VTI.
    vti_starts: Vec<u64>,
    samples: usize,
}

fn scalar(kind: ArrayKind) -> ScalarKind {
    match kind {
        ArrayKind::U8 => ScalarKind::U8,
        ArrayKind::U16 => ScalarKind::U16,
        ArrayKind::F32 => ScalarKind::F32,
    }
}

impl ArrayFiles {
    /// `NAME.npy` for each of `decls` and `workspace.vti` (its arrays in that order) in `dir`,
    /// for a grid `frame`, with their headers written.
    pub fn create(dir: &Path, frame: &GridFrame, decls: &[ArrayDecl]) -> Result<Self, WriteError> {
        let [nx, ny, nz] = frame.dims;
        let samples = nx * ny * nz;
        let columns: Vec<(&str, ScalarKind)> = decls
            .iter()
            .map(|decl| (decl.name, scalar(decl.kind)))
            .collect();
        let mut npy = Vec::with_capacity(decls.len());
        for &(name, kind) in &columns {
            let mut file = PlacedFile::create(&dir.join(format!("{name}.npy")))?;
            let preamble = npy_preamble(kind.npy_descr(), &[nz, ny, nx]);
            file.write_at(0, |w| w.write_all(&preamble))?;
            npy.push((file, preamble.len() as u64));
        }
        let mut vti = PlacedFile::create(&dir.join("workspace.vti"))?;
        let header = xml_header(frame, &columns, samples);
        vti.write_at(0, |w| w.write_all(header.as_bytes()))?;
        let mut at = header.len() as u64;
        let mut vti_starts = Vec::with_capacity(decls.len());
        for &(_, kind) in &columns {
            let bytes = (samples * kind.size_bytes()) as u64;
            vti.write_at(at, |w| w.write_all(&bytes.to_le_bytes()))?;
            vti_starts.push(at + BLOCK_HEADER as u64);
            at += BLOCK_HEADER as u64 + bytes;
        }
        vti.write_at(at, |w| w.write_all(TRAILER))?;
        Ok(ArrayFiles {
            decls: decls.to_vec(),
            npy,
            vti,
            vti_starts,
            samples,
        })
    }

    /// Samples `range` of every array from `arrays` (whose arrays each hold the whole grid)
    /// to their places in every file: the NumPy files side by side, beside the VTI.
    pub fn write(&mut self, arrays: &MapArrays, range: Range<usize>) -> Result<(), WriteError> {
        assert!(range.end <= self.samples, "samples beyond the grid");
        let reachable: Vec<u8> = arrays.reasons[range.clone()]
            .iter()
            .map(|&r| (r == 0) as u8)
            .collect();
        let data: Vec<ArrayData> = self
            .decls
            .iter()
            .map(|decl| slice_of(decl, arrays, range.clone(), &reachable))
            .collect();
        let offset = |data: &ArrayData| (range.start * data.kind().size_bytes()) as u64;
        let (npy, vti) = rayon::join(
            || {
                self.npy
                    .par_iter_mut()
                    .zip(&data)
                    .try_for_each(|((file, start), data)| {
                        file.write_at(*start + offset(data), |w| data.write_le(w))
                    })
            },
            || {
                self.vti_starts
                    .iter()
                    .zip(&data)
                    .try_for_each(|(start, data)| {
                        self.vti
                            .write_at(start + offset(data), |w| data.write_le(w))
                    })
            },
        );
        npy.and(vti)
    }

    /// Renames every file to its name once synced, side by side, the files done shown as
    /// `progress` ("exports").
    pub fn persist(self, progress: &dyn Progress) -> Result<(), WriteError> {
        let mut files: Vec<PlacedFile> = self.npy.into_iter().map(|(file, _)| file).collect();
        files.push(self.vti);
        progress.start("exports", "files", files.len() as u64);
        // The count and its report under one lock, so that the bar never moves back.
        let done = Mutex::new(0u64);
        let result = files.into_par_iter().try_for_each(|file| {
            file.persist()?;
            if let Ok(mut done) = done.lock() {
                *done += 1;
                progress.set(*done);
            }
            Ok(())
        });
        progress.finish();
        result
    }
}

/// Samples `range` of the array `decl` names (`reachable`: the range's reachable flags).
fn slice_of<'a>(
    decl: &ArrayDecl,
    arrays: &'a MapArrays,
    range: Range<usize>,
    reachable: &'a [u8],
) -> ArrayData<'a> {
    match decl.source {
        ArraySource::Reachable => ArrayData::U8(reachable),
        ArraySource::Reasons => ArrayData::U16(&arrays.reasons[range]),
        ArraySource::Metric(index) => ArrayData::F32(&arrays.metric(index)[range]),
        ArraySource::RoundTrip => ArrayData::F32(&arrays.roundtrip_mm[range]),
        ArraySource::Dynamics(index) => ArrayData::F32(&arrays.dynamics_value(index)[range]),
    }
}
