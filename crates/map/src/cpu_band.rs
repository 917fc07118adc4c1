//! A band of a layer (a run of tiles along x in one row of tiles) evaluated into columns that
//! stay in the cache, then streamed to the map's arrays a row at a time ([`crate::stream`]):
//! the tiles write their rows in pieces a tile wide, and each such piece would read its lines
//! of the arrays from memory first. A band is at most [`BAND_ROW_SAMPLES`] wide, so that its
//! memory is bounded whatever the grid.

use crate::contract::METRICS;
use crate::stream::{fence, stream_copy};
use crate::SlabColumns;

/// Most samples of a band's row: 64 tiles of 16.
pub(crate) const BAND_ROW_SAMPLES: usize = 1024;

/// Bytes of one band: its rows of [`BAND_ROW_SAMPLES`] samples of reason bits, metrics and
/// (with `joints`) joint values.
pub(crate) fn band_bytes(rows: usize, joints: bool) -> u64 {
    let per_sample = 2 + 4 * METRICS.len() + if joints { 12 } else { 0 };
    (rows * BAND_ROW_SAMPLES * per_sample) as u64
}

/// The contract's columns (reasons, metrics and, where the slab keeps them, joint values)
/// for one band, and where in the layer it lies.
pub(crate) struct Band {
    reasons: Vec<u16>,
    metrics: Vec<Vec<f32>>,
    joints: Option<[Vec<f32>; 3]>,
    /// Samples from one of the band's rows to the next: the layer's row where that is at
    /// most [`BAND_ROW_SAMPLES`], so that a band of whole rows is one run, as in the layer.
    stride: usize,
    /// The layer's rows `rows[0]..rows[1]` and its samples `x[0]..x[1]` along them.
    rows: [u32; 2],
    x: [u32; 2],
}

impl Band {
    /// An empty band of `rows` rows for a layer of rows of `nx`, with joint values if
    /// `joints`.
    pub fn new(nx: usize, rows: usize, joints: bool) -> Self {
        let stride = nx.min(BAND_ROW_SAMPLES);
        let samples = rows * stride;
        Band {
            stride,
            reasons: vec![0; samples],
            metrics: vec![vec![0.0; samples]; METRICS.len()],
            joints: joints.then(|| std::array::from_fn(|_| vec![0.0; samples])),
            rows: [0; 2],
            x: [0; 2],
        }
    }

    /// Room for the tile of samples `ix[0]..=ix[1]` × rows `iy[0]..=iy[1]`: the band grows
    /// by it where the tile continues it, else the band is first streamed to `out` (the
    /// layer's columns, rows of `nx`) and starts again at the tile. Returns the band's
    /// sample where the tile's first row starts; its rows are [`Band::stride`] apart.
    pub fn place(&mut self, ix: [u32; 2], iy: [u32; 2], out: &mut SlabColumns, nx: usize) -> usize {
        let width = ix[1] - ix[0] + 1;
        let continues = self.rows == [iy[0], iy[1] + 1]
            && self.x[1] == ix[0]
            && (self.x[1] - self.x[0] + width) as usize <= self.stride;
        if !continues {
            self.stream_to(out, nx);
            (self.rows, self.x) = ([iy[0], iy[1] + 1], [ix[0]; 2]);
        }
        let at = (self.x[1] - self.x[0]) as usize;
        self.x[1] += width;
        at
    }

    /// The band's columns, for `SlabColumns::write_lanes` (the round trip and dynamics go
    /// straight to the map's arrays, sample by sample).
    pub fn columns(&mut self) -> SlabColumns<'_> {
        SlabColumns {
            reasons: &mut self.reasons,
            metrics: self.metrics.iter_mut().map(Vec::as_mut_slice).collect(),
            roundtrip: None,
            dynamics: Vec::new(),
            joints: self
                .joints
                .as_mut()
                .map(|q| q.each_mut().map(Vec::as_mut_slice)),
        }
    }

    /// Samples from one of the band's rows to the next.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// What the band holds, to its place in `out` (the layer's columns, rows of `nx`), every
    /// column the band keeps, then fenced; the band is empty after. A band of whole rows goes
    /// as one run a column (a row at a time, the lines where two rows meet would be written
    /// twice, half by streaming stores).
    pub fn stream_to(&mut self, out: &mut SlabColumns, nx: usize) {
        let width = (self.x[1] - self.x[0]) as usize;
        let rows = (self.rows[1] - self.rows[0]) as usize;
        let (runs, run) = if width == nx {
            (1, rows * nx)
        } else {
            (rows, width)
        };
        for r in 0..runs {
            let to = (self.rows[0] as usize + r) * nx + self.x[0] as usize..;
            let from = r * self.stride..;
            let copy = |to: &mut [f32], from: &[f32]| stream_copy(&mut to[..run], &from[..run]);
            let reasons = &mut out.reasons[to.clone()];
            stream_copy(&mut reasons[..run], &self.reasons[from.clone()][..run]);
            for (to_column, from_column) in out.metrics.iter_mut().zip(&self.metrics) {
                copy(&mut to_column[to.clone()], &from_column[from.clone()]);
            }
            if let (Some(to_q), Some(from_q)) = (out.joints.as_mut(), &self.joints) {
                for (to_column, from_column) in to_q.iter_mut().zip(from_q) {
                    copy(&mut to_column[to.clone()], &from_column[from.clone()]);
                }
            }
        }
        fence();
        self.x[1] = self.x[0];
    }
}
