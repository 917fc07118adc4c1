//! Map summaries from the per-layer reductions (DESIGN §3 and §5): volume, z range, the
//! per-layer centred disc, the largest-volume centred cylinder and the tallest cylinder of a
//! given diameter. z points down, so a cylinder's `z_top_mm` is its smaller z.

use serde::{Deserialize, Serialize};

use deltaspace_model::{evaluate, GridSpec, Model};
use glam::DVec3;

use crate::contract::{dynamics_index, DynamicsStats, MapDynamics, LAYER_REDUCTIONS};
use crate::{LayerStats, Thresholds};

/// A centred vertical cylinder (axis x = y = 0) whose every grid layer is reachable out to
/// its radius. Height is the distance between its first and last layer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cylinder {
    pub diameter_mm: f64,
    pub height_mm: f64,
    pub z_top_mm: f64,
    pub z_bottom_mm: f64,
}

/// The tallest centred cylinder of a requested diameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CylinderAtDiameter {
    pub diameter_mm: f64,
    pub height_mm: f64,
    /// `None` when no layer holds a disc of this diameter.
    pub z_top_mm: Option<f64>,
    pub z_bottom_mm: Option<f64>,
}

/// What summary.json holds (DESIGN §5 names every field): the map's identity and grid, its
/// [`Reductions`] (flattened, in their order), and the run's timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub robot: String,
    pub backend: String,
    pub adapter: String,
    pub step_mm: f64,
    pub box_mm: [f64; 6],
    /// The faces of `box_mm` that reachable samples touch, from [`FACES`]: the box cuts the
    /// workspace there, so the volume, sections and cylinders are those of the clipped part.
    /// Empty when the box holds the whole workspace (the default box always does).
    #[serde(default)]
    pub clipped_faces: Vec<String>,
    pub dims: [u32; 3],
    pub samples: u64,
    /// The preset this robot is, field for field (its name aside), whose published facts the
    /// report holds up against the map; absent for any other robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    #[serde(flatten)]
    pub reductions: Reductions,
    /// Evaluation time, s (DESIGN §5); also in `run`.
    pub seconds: f64,
    pub samples_per_s: f64,
    /// What differs between identical runs: their timing and memory.
    pub run: RunStats,
    /// |FK(IK(p)) − p| statistics of a `--roundtrip` map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roundtrip: Option<super::roundtrip::RoundTrip>,
    /// The dynamics of a `map --accel` (shared DESIGN §9).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamics: Option<DynamicsSummary>,
    /// The values of a `map --firmware` ([`crate::firmware`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub firmware: Option<crate::firmware::FirmwareSettings>,
    /// The working area of a `map --area` (shared DESIGN §9); absent without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<crate::area::AreaSummary>,
    /// The meshes of a `map --mesh` (shared DESIGN §9).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<MeshSummary>,
    /// A rotary preset's claimed working volume held against the robot (`RotaryClaim`);
    /// absent for any other robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub claim: Option<ClaimSummary>,
}

/// How much of the volume a maker or a firmware claims for a preset the f64 reference
/// reaches, on a grid of the map's step (summary.json's `claim`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimSummary {
    /// Who claims it, and where.
    pub source: String,
    pub radius_mm: f64,
    /// The claimed cylinder's top and bottom (z down), and the deepest z of the whole volume.
    pub z_top_mm: f64,
    pub z_bottom_mm: f64,
    pub z_end_mm: f64,
    pub samples: u64,
    pub reachable: u64,
    pub reachable_fraction: f64,
}

/// One mesh a `map --mesh` wrote (`crate::mesh`), as summary.json's `meshes` lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshSummary {
    /// "workspace", "cylinder" or "where".
    pub name: String,
    /// The files written, one per format; none for an empty mesh (nothing to enclose).
    pub files: Vec<String>,
    pub vertices: u64,
    pub triangles: u64,
    /// Enclosed volume, L (the divergence theorem over the triangles).
    pub volume_l: f64,
    pub area_m2: f64,
    /// Directed edges without exactly one reverse partner: 0 for a closed, consistently
    /// oriented mesh.
    pub unpaired_edges: u64,
    /// "z_down" (the tool's frame) or "z_up" (turned 180° about x).
    pub frame: String,
    /// The region's condition (`where` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub condition: Option<String>,
    /// The process's peak as estimated before this mesh was built, MiB: what it held then
    /// and the mesh's bound (its crossed cubes' triangles at `MESH_BYTES_PER_TRIANGLE`);
    /// absent for the cylinder, which is small.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimated_peak_mib: Option<f64>,
}

/// The summary's `dynamics`: the request and the extremes of [`crate::contract::DYNAMICS`]
/// over every reachable sample (`None` where no sample is reachable, or, for the smallest
/// `accel_max`, without an effort limit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicsSummary {
    pub accel_mm_s2: f64,
    pub payload_kg: f64,
    /// "N" (linear) or "N·m" (rotary).
    pub effort_unit: String,
    /// `[actuators] force_max_n`, the limit `accel_max` is of.
    pub effort_max: Option<f64>,
    pub hold_max: Option<f64>,
    pub worst_max: Option<f64>,
    pub accel_max_min_mm_s2: Option<f64>,
    /// The larger of the two below.
    pub leg_force_worst_max_n: Option<f64>,
    pub leg_tension_worst_max_n: Option<f64>,
    pub leg_compression_worst_max_n: Option<f64>,
}

/// The `dynamics` key of the larger of the worst leg tension and compression: the one value
/// of the object that is neither the request nor a [`crate::contract::DYNAMICS`] value's
/// extreme (those are keyed by their `summary` names).
pub const LEG_FORCE_KEY: &str = "leg_force_worst_max_n";

impl DynamicsSummary {
    /// Over `layers`, for the map's `request`.
    pub fn over(layers: &[LayerStats], request: &MapDynamics) -> Self {
        let all = layers.iter().fold(DynamicsStats::default(), |all, layer| {
            all.combine(&layer.dynamics)
        });
        let get = |name| all.get(dynamics_index(name));
        let tension = get("leg_tension_worst");
        let compression = get("leg_compression_worst");
        DynamicsSummary {
            accel_mm_s2: request.accel_mm_s2,
            payload_kg: request.masses.payload_kg(),
            effort_unit: "N".into(),
            effort_max: request.effort_max,
            hold_max: get("effort_hold"),
            worst_max: get("effort_worst"),
            accel_max_min_mm_s2: request.effort_max.and(get("accel_max")),
            leg_force_worst_max_n: match (tension, compression) {
                (Some(t), Some(c)) => Some(t.max(c)),
                (t, c) => t.or(c),
            },
            leg_tension_worst_max_n: tension,
            leg_compression_worst_max_n: compression,
        }
    }
}

/// The run of a map, the part of summary.json that differs between identical maps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Evaluation and reduction time, s (no export, no set-up), as top-level `seconds`.
    pub seconds: f64,
    pub samples_per_s: f64,
    /// Peak resident memory of the process when the summary was written (after the arrays
    /// and figures), MiB; `None` where the platform does not say (Linux does).
    pub peak_rss_mib: Option<f64>,
    /// The whole command until the summary was written, s: set-up, evaluation, exports and
    /// figures.
    pub total_seconds: f64,
    /// What [`crate::MemoryEstimate`] said the peak would be, MiB, before the map ran
    /// (`--max-memory-mib` is held against it), or a mesh's own estimate where larger (made
    /// before it is built, once its bound is known; `meshes[].estimated_peak_mib`); `None`
    /// where no estimate was made.
    #[serde(default)]
    pub estimated_peak_mib: Option<f64>,
    /// The run's phases in order and each one's wall time, s (`map` fills them in: set-up,
    /// adapter, evaluation, readback, summary, exports, meshes, the figures' steps); they add
    /// up to `total_seconds`, which ends before summary.json's last write.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phases: Vec<crate::PhaseTime>,
}

/// The six faces of a box, as `clipped_faces` names them.
pub const FACES: [&str; 6] = ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"];

/// The faces of `grid`'s box that reachable samples touch. The z faces come from the
/// layers' own counts (the first and last layer); the x and y faces from the f64 reference
/// over the side faces' nodes (2·(nx + ny)·nz points, a small fraction of the map).
pub fn clipped_faces(model: &Model, grid: &GridSpec, layers: &[LayerStats]) -> Vec<String> {
    use rayon::prelude::*;
    let [nx, ny, nz] = grid.dims;
    let reachable = |i, j, k| evaluate(model, DVec3::from_array(grid.position(i, j, k))).reachable;
    let side = |face: usize| -> bool {
        (0..nz).into_par_iter().any(|k| match face {
            0 | 1 => {
                let i = if face == 0 { 0 } else { nx - 1 };
                (0..ny).any(|j| reachable(i, j, k))
            }
            _ => {
                let j = if face == 2 { 0 } else { ny - 1 };
                (0..nx).any(|i| reachable(i, j, k))
            }
        })
    };
    let touched = [
        side(0),
        side(1),
        side(2),
        side(3),
        layers.first().is_some_and(|layer| layer.reachable() > 0),
        layers.last().is_some_and(|layer| layer.reachable() > 0),
    ];
    FACES
        .iter()
        .zip(touched)
        .filter(|(_, touched)| *touched)
        .map(|(face, _)| face.to_string())
        .collect()
}

/// VmHWM of /proc/self/status: the process's peak resident set, MiB.
pub fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|line| line.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Radius of the largest centred disc of layer `stats` with no unreachable sample inside,
/// capped by the box: 0 for a layer with nothing reachable.
pub fn disc_radius(stats: &LayerStats, grid: &GridSpec) -> f64 {
    if stats.reachable() == 0 {
        return 0.0;
    }
    let inscribed = grid.inscribed_radius();
    stats
        .min_unreachable_radius()
        .map_or(inscribed, |r| r.min(inscribed))
}

/// The largest-volume centred cylinder over contiguous layer ranges (O(layers²)).
pub fn largest_cylinder(radii: &[f64], grid: &GridSpec) -> Option<Cylinder> {
    let mut best: Option<(f64, Cylinder)> = None;
    for top in 0..radii.len() {
        let mut radius = f64::INFINITY;
        for (bottom, &layer_radius) in radii.iter().enumerate().skip(top) {
            radius = radius.min(layer_radius);
            if radius <= 0.0 {
                break;
            }
            let height = (bottom - top) as f64 * grid.step;
            let volume = std::f64::consts::PI * radius * radius * height;
            if volume > 0.0 && best.is_none_or(|(v, _)| volume > v) {
                best = Some((
                    volume,
                    Cylinder {
                        diameter_mm: 2.0 * radius,
                        height_mm: height,
                        z_top_mm: grid.layer_z(top as u32),
                        z_bottom_mm: grid.layer_z(bottom as u32),
                    },
                ));
            }
        }
    }
    best.map(|(_, cylinder)| cylinder)
}

/// The tallest run of layers whose disc holds `diameter`.
pub fn cylinder_at_diameter(radii: &[f64], grid: &GridSpec, diameter: f64) -> CylinderAtDiameter {
    let mut best: Option<(usize, usize)> = None;
    let mut start = None;
    for (k, &radius) in radii.iter().enumerate() {
        if 2.0 * radius >= diameter {
            let top = *start.get_or_insert(k);
            if best.is_none_or(|(a, b)| k - top > b - a) {
                best = Some((top, k));
            }
        } else {
            start = None;
        }
    }
    CylinderAtDiameter {
        diameter_mm: diameter,
        height_mm: best.map_or(0.0, |(a, b)| (b - a) as f64 * grid.step),
        z_top_mm: best.map(|(a, _)| grid.layer_z(a as u32)),
        z_bottom_mm: best.map(|(_, b)| grid.layer_z(b as u32)),
    }
}

/// Everything in [`Summary`] that follows from the layers; a sweep's row holds these too.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reductions {
    pub reachable: u64,
    pub volume_l: f64,
    /// [z_min, z_max] of reachable layers; `None` for an empty workspace.
    pub z_range_mm: Option<[f64; 2]>,
    pub max_disc_diameter_mm: f64,
    pub max_disc_z_mm: Option<f64>,
    pub cylinder: Option<Cylinder>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cylinder_at_diameter: Option<CylinderAtDiameter>,
    /// Mean lci over reachable samples; `None` (null) for an empty workspace, a mean over no
    /// samples (0 before the session of 2026-12-25, eighth, which ranked empty designs).
    pub gci: Option<f64>,
    pub near_type1: u64,
    pub near_type2: u64,
    pub thresholds: Thresholds,
    pub ball_joint_limited: u64,
    pub assembly_mode_excluded: u64,
    /// The contract's metric extremes over reachable samples, e.g. `sigma_min_min`.
    #[serde(flatten)]
    pub extremes: Extremes,
}

/// The extremes of [`LAYER_REDUCTIONS`] (their minima and maxima of a metric) over the whole
/// map, in declaration order, each `None` for an empty workspace; written as top-level keys.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Extremes {
    pub values: Vec<(&'static str, Option<f64>)>,
}

impl Extremes {
    /// The value of extreme `name`, if it is one.
    pub fn get(&self, name: &str) -> Option<Option<f64>> {
        self.values
            .iter()
            .find(|(key, _)| *key == name)
            .map(|(_, value)| *value)
    }

    fn over(layers: &[LayerStats]) -> Self {
        let all = layers
            .iter()
            .fold(LayerStats::default(), |all, layer| all.combine(layer));
        let values = LAYER_REDUCTIONS
            .iter()
            .enumerate()
            .filter(|(_, reduction)| reduction.op.is_extreme())
            .map(|(index, reduction)| (reduction.name, all.extreme(index)))
            .collect();
        Extremes { values }
    }
}

impl Serialize for Extremes {
    fn serialize<S: serde::Serializer>(&self, out: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = out.serialize_map(Some(self.values.len()))?;
        for (name, value) in &self.values {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Extremes {
    /// Keeps the declared extremes among the keys it is given (a flattened remainder), in
    /// declaration order; an older summary without one reads it as `None`.
    fn deserialize<D: serde::Deserializer<'de>>(input: D) -> Result<Self, D::Error> {
        let map = <serde_json::Map<String, serde_json::Value>>::deserialize(input)?;
        let values = LAYER_REDUCTIONS
            .iter()
            .filter(|reduction| reduction.op.is_extreme())
            .map(|reduction| {
                let value = map.get(reduction.name).and_then(serde_json::Value::as_f64);
                (reduction.name, value)
            })
            .collect();
        Ok(Extremes { values })
    }
}

/// The map's reductions from its layers'.
pub fn reduce(
    layers: &[LayerStats],
    grid: &GridSpec,
    thresholds: Thresholds,
    diameter: Option<f64>,
) -> Reductions {
    let total = |name: &str| -> u64 {
        let index = LAYER_REDUCTIONS
            .iter()
            .position(|reduction| reduction.name == name)
            .expect("a reduction of the contract");
        layers.iter().map(|layer| layer.count(index)).sum()
    };
    let radii: Vec<f64> = layers
        .iter()
        .map(|stats| disc_radius(stats, grid))
        .collect();
    let reachable: u64 = layers.iter().map(LayerStats::reachable).sum();
    let lci_sum: f64 = layers.iter().map(LayerStats::lci_sum).sum();
    let reachable_layers: Vec<usize> = (0..layers.len())
        .filter(|&k| layers[k].reachable() > 0)
        .collect();
    let z_range_mm = match (reachable_layers.first(), reachable_layers.last()) {
        (Some(&a), Some(&b)) => Some([grid.layer_z(a as u32), grid.layer_z(b as u32)]),
        _ => None,
    };
    let widest = (0..radii.len())
        .filter(|&k| radii[k] > 0.0)
        .max_by(|&a, &b| radii[a].total_cmp(&radii[b]));
    Reductions {
        reachable,
        volume_l: reachable as f64 * grid.step.powi(3) * 1e-6,
        z_range_mm,
        max_disc_diameter_mm: widest.map_or(0.0, |k| 2.0 * radii[k]),
        max_disc_z_mm: widest.map(|k| grid.layer_z(k as u32)),
        cylinder: largest_cylinder(&radii, grid),
        cylinder_at_diameter: diameter.map(|d| cylinder_at_diameter(&radii, grid, d)),
        gci: (reachable > 0).then(|| lci_sum / reachable as f64),
        near_type1: total("near_type1"),
        near_type2: total("near_type2"),
        thresholds,
        ball_joint_limited: total("ball_joint_limited"),
        assembly_mode_excluded: total("assembly_mode"),
        extremes: Extremes::over(layers),
    }
}
