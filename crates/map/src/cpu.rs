//! The f64 reference evaluator over rayon: the same grid indices the GPU evaluates. Each
//! layer is one task, cut into tiles of [`TILE_X`] × [`TILE_Y`] samples, each tile one batch
//! of the reference's lanes ([`evaluate_lanes`]) folded in a fixed order, so that a map is
//! the same bit for bit from run to run and for any number of threads.

use rayon::prelude::*;

use deltaspace_model::{
    box_fails_a_leg, evaluate_lanes_in, sphere_intersection, GridSpec, LaneNeeds, LanePoints,
    LaneSamples, LaneWork, Model, Point,
};

use crate::contract::{DynamicsRecord, MapDynamics, MetricLanes};
use crate::cpu_band::{band_bytes, Band};
use crate::{Evaluator, EvaluatorMemory, LayerStats, MapError, Slab, SlabColumns, Thresholds};

/// Most samples one CPU slab holds, so that progress moves and a slab buffer (a check's)
/// stays bounded.
const MAX_SLAB_SAMPLES: u64 = 1 << 24;
/// Samples of one tile.
pub const CPU_TILE_SAMPLES: usize = TILE;
/// Samples along x of one tile.
const TILE_X: u32 = 16;
/// Rows of one tile.
const TILE_Y: u32 = 8;
const TILE: usize = (TILE_X * TILE_Y) as usize;

/// The smallest x² + y² over samples `ix[0]..=ix[1]` × `iy[0]..=iy[1]` of layer `k`, mm²: the
/// smallest x² plus the smallest y² (a rounded sum is monotone in each term, so this is the
/// smallest of the rounded x² + y² exactly).
fn tile_min_r2(grid: &GridSpec, ix: [u32; 2], iy: [u32; 2], k: u32) -> f64 {
    let min_square = |axis: usize, range: [u32; 2]| {
        (range[0]..=range[1])
            .map(|i| {
                let c = grid.position(i, i, k)[axis];
                c * c
            })
            .fold(f64::INFINITY, f64::min)
    };
    min_square(0, ix) + min_square(1, iy)
}

/// One tile of a layer: its samples `ix[0]..=ix[1]` × `iy[0]..=iy[1]` and its corners.
struct Tile {
    ix: [u32; 2],
    iy: [u32; 2],
    lo: Point,
    hi: Point,
}

/// The tiles of layer `k`, rows of them in y, each [`TILE_X`] × [`TILE_Y`] (smaller at the
/// grid's far edges).
fn tiles(grid: &GridSpec, k: u32) -> impl Iterator<Item = Tile> + '_ {
    (0..grid.ny())
        .step_by(TILE_Y as usize)
        .flat_map(move |iy0| {
            let iy1 = (iy0 + TILE_Y).min(grid.ny()) - 1;
            (0..grid.nx()).step_by(TILE_X as usize).map(move |ix0| {
                let ix1 = (ix0 + TILE_X).min(grid.nx()) - 1;
                Tile {
                    ix: [ix0, ix1],
                    iy: [iy0, iy1],
                    lo: Point::from_array(grid.position(ix0, iy0, k)),
                    hi: Point::from_array(grid.position(ix1, iy1, k)),
                }
            })
        })
}

/// Whether a summary-only map skips `tile`: a bound proves every sample fails a leg, and
/// the robot has no cone (whose count of refused samples needs each sample's bits), so the
/// layer needs only the tile's smallest r² (LayerStats::add_leg_failures).
fn summary_skips(model: &Model, tile: &Tile) -> bool {
    model.ball_joint_cone_deg().is_none() && box_fails_a_leg(model, tile.lo, tile.hi)
}

/// One tile's evaluated lanes, for [`fold_and_write`].
struct Batch<'a> {
    tile: &'a Tile,
    lanes: &'a LaneSamples<TILE>,
    points: &'a LanePoints<TILE>,
    thresholds: &'a Thresholds,
}

/// Folds a tile's lanes into `stats` and writes them to `band` (a full map's), by way of
/// `metrics`: the lane loops compiled for the widest vectors the CPU has, as the model's
/// `evaluate_lanes` is, with the same values bit for bit (no fused multiply-add, so every
/// operation rounds as in the baseline build).
fn fold_and_write(
    batch: &Batch,
    metrics: &mut MetricLanes<TILE>,
    stats: &mut LayerStats,
    band: Option<(&mut SlabColumns, [usize; 2])>,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, checked just above.
            return unsafe { fold_and_write_avx512(batch, metrics, stats, band) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { fold_and_write_avx2(batch, metrics, stats, band) };
        }
    }
    fold_and_write_body(batch, metrics, stats, band)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn fold_and_write_avx512(
    batch: &Batch,
    metrics: &mut MetricLanes<TILE>,
    stats: &mut LayerStats,
    band: Option<(&mut SlabColumns, [usize; 2])>,
) {
    fold_and_write_body(batch, metrics, stats, band)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn fold_and_write_avx2(
    batch: &Batch,
    metrics: &mut MetricLanes<TILE>,
    stats: &mut LayerStats,
    band: Option<(&mut SlabColumns, [usize; 2])>,
) {
    fold_and_write_body(batch, metrics, stats, band)
}

#[inline(always)]
fn fold_and_write_body(
    batch: &Batch,
    metrics: &mut MetricLanes<TILE>,
    stats: &mut LayerStats,
    band: Option<(&mut SlabColumns, [usize; 2])>,
) {
    let Batch {
        tile,
        lanes,
        points,
        thresholds,
    } = *batch;
    metrics.fill(lanes, points.len);
    stats.add_lanes(metrics, points, thresholds);
    if let Some((columns, at_stride)) = band {
        // A row of the tile is a run of samples in the band's columns.
        let ([ix0, ix1], [iy0, iy1]) = (tile.ix, tile.iy);
        let shape = [(iy1 - iy0 + 1) as usize, (ix1 - ix0 + 1) as usize];
        // A whole tile with its shape a constant, so that the loops unroll.
        const WHOLE: [usize; 2] = [TILE_Y as usize, TILE_X as usize];
        if shape == WHOLE {
            columns.write_lanes(at_stride, metrics, &lanes.q, 0, WHOLE);
        } else {
            columns.write_lanes(at_stride, metrics, &lanes.q, 0, shape);
        }
    }
}

/// What a slab asks beyond the contract's columns, sample by sample over `tile`'s lanes:
/// the dynamics of each reachable sample (folded into `stats`, written where there are
/// columns) and the round trip |FK(IK(p)) − p|.
fn extras(
    slab: &Slab,
    tile: &Tile,
    points: &LanePoints<TILE>,
    lanes: &LaneSamples<TILE>,
    stats: &mut LayerStats,
    mut out: Option<&mut SlabColumns>,
) {
    let nx = slab.grid.nx();
    let mut lane = 0;
    for j in tile.iy[0]..=tile.iy[1] {
        for i in tile.ix[0]..=tile.ix[1] {
            let p = Point::new(points.x[lane], points.y[lane], points.z[lane]);
            let index = (i + j * nx) as usize;
            let sample = lanes.sample(lane);
            lane += 1;
            if let Some(dynamics) = &slab.dynamics {
                let record = if sample.reachable {
                    let values = dynamics.sample(slab.model, p);
                    stats.dynamics.add(&values);
                    DynamicsRecord::from_sample(&values)
                } else {
                    MapDynamics::none()
                };
                if let Some(out) = out.as_mut() {
                    out.write_dynamics(index, &record);
                }
            }
            if let (true, Some(out)) = (slab.roundtrip, out.as_mut()) {
                let back = sample
                    .reachable
                    .then(|| sphere_intersection(slab.model, sample.q).ok())
                    .flatten();
                out.write_roundtrip(index, back.map(|back| (back - p).length() as f32));
            }
        }
    }
}

/// Samples one batch of a design sweep holds (about a second on two cores).
const CPU_BATCH_SAMPLES: u64 = 1 << 23;

#[derive(Debug, Default)]
pub struct CpuEvaluator;

impl CpuEvaluator {
    /// Samples of a summary-only map of `model` over `grid` that the evaluator evaluates: all
    /// of them but those in tiles the box test skips (a robot without a cone). `bench` weighs
    /// its flop count with it.
    pub fn summary_samples_evaluated(model: &Model, grid: &GridSpec) -> u64 {
        (0..grid.nz())
            .flat_map(|k| tiles(grid, k))
            .filter(|tile| !summary_skips(model, tile))
            .map(|tile| ((tile.ix[1] - tile.ix[0] + 1) * (tile.iy[1] - tile.iy[0] + 1)) as u64)
            .sum()
    }
}

impl Evaluator for CpuEvaluator {
    fn backend_name(&self) -> &'static str {
        "cpu"
    }

    fn adapter(&self) -> String {
        format!(
            "f64 reference, rayon × {} threads",
            rayon::current_num_threads()
        )
    }

    fn design_batch_samples(&self) -> u64 {
        CPU_BATCH_SAMPLES
    }

    fn max_slab_layers(&self, grid: &GridSpec, _with_samples: bool) -> u32 {
        (MAX_SLAB_SAMPLES / grid.layer_len().max(1)).clamp(1, grid.nz() as u64) as u32
    }

    /// A few tiles' lanes per thread, and for a map with samples a band per thread (about
    /// 0.4 MiB: `band_bytes`), from which each sample's values are streamed into the map's
    /// arrays.
    fn host_memory(&self, _grid: &GridSpec, with_samples: bool) -> EvaluatorMemory {
        let bands = rayon::current_num_threads() as u64 * band_bytes(TILE_Y as usize, true);
        EvaluatorMemory {
            during: if with_samples { bands } else { 0 },
            after: 0,
        }
    }

    fn evaluate_slab(
        &mut self,
        slab: &Slab,
        out: Option<SlabColumns<'_>>,
    ) -> Result<Vec<LayerStats>, MapError> {
        if let Some(out) = &out {
            out.check(slab)?;
        }
        let grid = slab.grid;
        let layer_len = grid.layer_len() as usize;
        let model = slab.model;
        // Only a summary-only map skips tiles (`summary_skips`).
        let summary = out.is_none();
        let needs = if summary {
            LaneNeeds::SUMMARY
        } else {
            LaneNeeds::ALL
        };
        let evaluate_layer = |k: u32, mut out: Option<SlabColumns>| {
            let mut stats = LayerStats::default();
            let mut lanes = LaneSamples::<TILE>::default();
            let mut work = LaneWork::<TILE>::default();
            let mut metrics = MetricLanes::<TILE>::default();
            let mut points = LanePoints::<TILE>::default();
            // A full map's band of tiles, streamed to `out` when a tile does not continue it.
            let nx = grid.nx() as usize;
            let mut band = out
                .as_ref()
                .map(|_| Band::new(nx, TILE_Y as usize, slab.joints));
            for tile in tiles(grid, k) {
                let ([ix0, ix1], [iy0, iy1]) = (tile.ix, tile.iy);
                if summary && summary_skips(model, &tile) {
                    stats.add_leg_failures(tile_min_r2(grid, tile.ix, tile.iy, k));
                    continue;
                }
                // Each coordinate as `grid.position` gives it, x once a column, y once a row.
                let z = grid.layer_z(k);
                let xs: [f64; TILE_X as usize] =
                    std::array::from_fn(|c| grid.position(ix0 + c as u32, 0, k)[0]);
                let width = (ix1 - ix0 + 1) as usize;
                for (row, j) in (iy0..=iy1).enumerate() {
                    let lanes = row * width..(row + 1) * width;
                    points.x[lanes.clone()].copy_from_slice(&xs[..width]);
                    points.y[lanes].fill(grid.position(0, j, k)[1]);
                }
                points.len = (iy1 - iy0 + 1) as usize * width;
                points.z[..points.len].fill(z);
                evaluate_lanes_in(model, &points, needs, &mut lanes, &mut work);
                let batch = Batch {
                    tile: &tile,
                    lanes: &lanes,
                    points: &points,
                    thresholds: &slab.thresholds,
                };
                match (band.as_mut(), out.as_mut()) {
                    (Some(band), Some(out)) => {
                        let at = band.place(tile.ix, tile.iy, out, nx);
                        let stride = band.stride();
                        let dest = Some((&mut band.columns(), [at, stride]));
                        fold_and_write(&batch, &mut metrics, &mut stats, dest);
                    }
                    _ => fold_and_write(&batch, &mut metrics, &mut stats, None),
                }
                if slab.dynamics.is_some() || slab.roundtrip {
                    extras(slab, &tile, &points, &lanes, &mut stats, out.as_mut());
                }
            }
            if let (Some(band), Some(out)) = (band.as_mut(), out.as_mut()) {
                band.stream_to(out, nx);
            }
            stats
        };
        let layers: Vec<u32> = (slab.z_begin..slab.z_begin + slab.layers).collect();
        let stats = match out {
            Some(out) => out
                .split(layer_len)
                .into_par_iter()
                .zip(layers.par_iter())
                .map(|(columns, &k)| evaluate_layer(k, Some(columns)))
                .collect(),
            None => layers
                .par_iter()
                .map(|&k| evaluate_layer(k, None))
                .collect(),
        };
        Ok(stats)
    }
}
