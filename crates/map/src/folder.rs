//! The map folder: what `deltaspace map` writes (summary.json, layers.csv, robot.toml and,
//! for a full map, workspace.vti, one .npy per array and any meshes), and its reader for `deltaspace
//! render`: the summary, the robot and the arrays (from the .npy files or, without them,
//! from workspace.vti). The folder is built beside the old one and swapped in as a whole
//! (`crate::swap`); [`owns`] names the entries a new map replaces.

use std::path::Path;

use deltaspace_model::{Geometry, GridSpec, Model};

use crate::contract::{layer_reduction_index, ArrayDecl, ArraySource, Extreme, ARRAYS, DYNAMICS};
use crate::export::{read_npy, read_vti, ArrayFiles, GridFrame, OwnedArray};
use crate::input::{read_capped, TOML_CAP};
use crate::{write_atomic, Error, MapArrays, Progress, Summary, WorkspaceMap};

const NEAR_TYPE1: usize = layer_reduction_index("near_type1");
const NEAR_TYPE2: usize = layer_reduction_index("near_type2");

/// The figures a map draws into its folder (`FigureRenderer::map_figures`).
pub const FIGURES: [&str; 5] = [
    "slice_xy.png",
    "slice_xy_mid.png",
    "slice_xz.png",
    "slice_yz.png",
    "view3d.png",
];

/// Whether the top-level entry `name` of a map folder is the map's own: summary.json,
/// layers.csv, robot.toml, the arrays (every `.npy` and `.vti`, of this version or an
/// older one) and the [`FIGURES`]. A new map drops the old folder's own entries and keeps
/// the others (`traj/`, `jointmap/`, `pose.png`, a user's notes).
pub fn owns(name: &str) -> bool {
    matches!(name, "summary.json" | "layers.csv" | "robot.toml")
        || name.ends_with(".npy")
        || name.ends_with(".vti")
        || FIGURES.contains(&name)
        || MESH_FILES.contains(&name)
}

/// The meshes a map may write (`map --mesh`): each of workspace, cylinder and where in
/// each format, and the workspace mesh's picture.
const MESH_FILES: [&str; 10] = [
    "mesh.png",
    "workspace.stl",
    "workspace.glb",
    "workspace.vtp",
    "cylinder.stl",
    "cylinder.glb",
    "cylinder.vtp",
    "where.stl",
    "where.glb",
    "where.vtp",
];

/// A saved map, ready to draw.
pub struct SavedMap {
    pub grid: GridSpec,
    pub arrays: MapArrays,
    pub summary: Summary,
    pub model: Model,
}

/// summary.json, layers.csv and, for a full map, workspace.vti and one .npy per array: the
/// files `streamed` holds where the map was streamed to them as it was evaluated
/// ([`crate::compute_map_into`]), else written here from the map's arrays.
pub fn write(
    out: &Path,
    map: &WorkspaceMap,
    summary: &Summary,
    geometry: &Geometry,
    streamed: Option<ArrayFiles>,
    progress: &dyn Progress,
) -> Result<(), Error> {
    write_summary(out, summary)?;
    let grid = &map.grid;
    // A map with dynamics adds each layer's dynamics extremes: `<value>_max` (or `_min`),
    // empty where no sample of the layer is reachable.
    let dynamics_columns: String = match map.dynamics {
        None => String::new(),
        Some(_) => DYNAMICS
            .iter()
            .map(|value| match value.extreme {
                Extreme::Max => format!(",{}_max", value.name),
                Extreme::Min => format!(",{}_min", value.name),
            })
            .collect(),
    };
    write_atomic(&out.join("layers.csv"), |w| {
        writeln!(
            w,
            "k,z_mm,reachable,disc_diameter_mm,gci,near_type1,near_type2{dynamics_columns}"
        )?;
        for (k, stats) in map.layers.iter().enumerate() {
            let disc = 2.0 * crate::disc_radius(stats, grid);
            let gci = if stats.reachable() > 0 {
                stats.lci_sum() / stats.reachable() as f64
            } else {
                0.0
            };
            write!(
                w,
                "{k},{},{},{disc},{gci},{},{}",
                grid.layer_z(k as u32),
                stats.reachable(),
                stats.count(NEAR_TYPE1),
                stats.count(NEAR_TYPE2)
            )?;
            if map.dynamics.is_some() {
                for index in 0..DYNAMICS.len() {
                    match stats.dynamics.get(index) {
                        Some(value) => write!(w, ",{value}")?,
                        None => write!(w, ",")?,
                    }
                }
            }
            writeln!(w)?;
        }
        Ok(())
    })?;
    match (streamed, &map.arrays) {
        (Some(files), _) => files.persist(progress)?,
        (None, Some(arrays)) => write_arrays(out, grid, arrays, progress)?,
        (None, None) => {}
    }
    write_atomic(&out.join("robot.toml"), |w| {
        w.write_all(geometry.to_toml().as_bytes())
    })
    .map_err(Error::from)
}

/// summary.json alone (`map` writes it again once its figures are drawn, with the run's
/// final time and memory).
pub fn write_summary(out: &Path, summary: &Summary) -> Result<(), Error> {
    let json = serde_json::to_string_pretty(summary).expect("plain JSON");
    write_atomic(&out.join("summary.json"), |w| writeln!(w, "{json}")).map_err(Error::from)
}

/// workspace.vti and one .npy per array of [`ARRAYS`] that `arrays` holds (`roundtrip_mm` in
/// round-trip maps, the dynamics values in maps with dynamics), all at once: the files a map
/// not streamed to its folder ([`ArrayFiles`]) writes.
fn write_arrays(
    out: &Path,
    grid: &GridSpec,
    arrays: &MapArrays,
    progress: &dyn Progress,
) -> Result<(), Error> {
    let decls: Vec<ArrayDecl> = ARRAYS
        .iter()
        .filter(|decl| match decl.source {
            ArraySource::RoundTrip => !arrays.roundtrip_mm.is_empty(),
            ArraySource::Dynamics(index) => !arrays.dynamics_value(index).is_empty(),
            _ => true,
        })
        .copied()
        .collect();
    let mut files = ArrayFiles::create(out, &grid_frame(grid), &decls)?;
    files.write(arrays, 0..arrays.reasons.len())?;
    files.persist(progress).map_err(Error::from)
}

/// Where `grid`'s samples lie, as the exports name it.
pub fn grid_frame(grid: &GridSpec) -> GridFrame {
    GridFrame {
        dims: grid.dims.map(|n| n as usize),
        origin: grid.origin,
        spacing: [grid.step; 3],
    }
}

/// The summary.json of the map folder `dir` alone (no arrays read).
pub fn load_summary(dir: &Path) -> Result<Summary, Error> {
    let summary_path = dir.join("summary.json");
    let origin = summary_path.display().to_string();
    let text = read_capped(&summary_path, TOML_CAP, "map summary").map_err(|err| {
        Error::input(
            &origin,
            format!("{err}; expected a folder written by `deltaspace map --out DIR`"),
        )
    })?;
    serde_json::from_str(&text).map_err(|err| Error::input(&origin, err))
}

/// Loads the map folder `dir`.
pub fn load(dir: &Path) -> Result<SavedMap, Error> {
    let summary = load_summary(dir)?;
    let origin = dir.join("summary.json").display().to_string();
    let dims = summary.dims;
    // The folder's own fields, not flags the user typed.
    let grid = GridSpec::from_box(summary.box_mm, summary.step_mm).map_err(|err| {
        Error::input(
            &origin,
            format!("box_mm and step_mm do not lay out a grid: {err}"),
        )
    })?;
    if grid.dims != dims {
        return Err(Error::input(
            &origin,
            format!(
                "dims {dims:?} do not match box_mm and step_mm (which give {:?})",
                grid.dims
            ),
        ));
    }
    // The folder's own robot, never a preset or a `--robot` the user did not type.
    let robot_path = dir.join("robot.toml");
    if !robot_path.is_file() {
        return Err(Error::input(
            robot_path.display(),
            "not found: a map folder holds the robot it was made for; expected a folder \
             written by `deltaspace map --out DIR`",
        ));
    }
    let (_, model) = crate::resolve_model(&robot_path.display().to_string())?;
    let arrays = if dir.join("reasons.npy").exists() {
        let mut arrays = read_npy_arrays(dir, &grid)?;
        // An exported metric whose .npy is gone is taken from workspace.vti, which holds
        // every array too (the `render` of a folder missing lci.npy failed on it).
        let lacking: Vec<usize> = ARRAYS
            .iter()
            .filter_map(|decl| match decl.source {
                ArraySource::Metric(index) if arrays.metric(index).is_empty() => Some(index),
                _ => None,
            })
            .collect();
        if !lacking.is_empty() && dir.join("workspace.vti").exists() {
            let mut from_vti = read_vti_arrays(dir, &grid)?;
            for index in lacking {
                if let Some(values) = from_vti.metrics.get_mut(index) {
                    arrays.metrics[index] = std::mem::take(values);
                }
            }
        }
        arrays
    } else if dir.join("workspace.vti").exists() {
        read_vti_arrays(dir, &grid)?
    } else {
        return Err(Error::input(
            dir.display(),
            "no per-sample arrays (reasons.npy or workspace.vti): was the map made with \
             --summary-only? Run `deltaspace map --out DIR` without it",
        ));
    };
    Ok(SavedMap {
        grid,
        arrays,
        summary,
        model,
    })
}

/// Takes array `decl` read back from `origin` into `arrays`, checking its type and length.
fn take(
    arrays: &mut MapArrays,
    decl: &ArrayDecl,
    data: OwnedArray,
    samples: usize,
    origin: &Path,
) -> Result<(), Error> {
    if data.len() != samples {
        return Err(Error::input(
            origin.display(),
            format!(
                "array '{}' has {} samples, the summary's grid {samples}",
                decl.name,
                data.len()
            ),
        ));
    }
    let wrong = |want: &str| {
        Error::input(
            origin.display(),
            format!("array '{}': expected {want} samples", decl.name),
        )
    };
    match (decl.source, data) {
        (ArraySource::Reasons, OwnedArray::U16(values)) => arrays.reasons = values,
        (ArraySource::Reasons, _) => return Err(wrong("uint16")),
        (ArraySource::Metric(index), OwnedArray::F32(values)) => arrays.metrics[index] = values,
        (ArraySource::RoundTrip, OwnedArray::F32(values)) => arrays.roundtrip_mm = values,
        (ArraySource::Dynamics(index), OwnedArray::F32(values)) => {
            arrays.dynamics.resize_with(DYNAMICS.len(), Vec::new);
            arrays.dynamics[index] = values
        }
        (ArraySource::Metric(_) | ArraySource::RoundTrip | ArraySource::Dynamics(_), _) => {
            return Err(wrong("float32"))
        }
        (ArraySource::Reachable, _) => {}
    }
    Ok(())
}

/// The arrays of [`ARRAYS`] found by `read` (`None`: absent). `reasons` is required; a
/// metric or round trip that a folder lacks (written before it was exported) stays empty.
fn read_arrays(
    grid: &GridSpec,
    origin: &Path,
    mut read: impl FnMut(&str) -> Result<Option<OwnedArray>, Error>,
) -> Result<MapArrays, Error> {
    let samples = grid.len() as usize;
    let mut arrays = MapArrays::with_capacity(0);
    for decl in ARRAYS {
        if decl.source == ArraySource::Reachable {
            continue;
        }
        match read(decl.name)? {
            Some(data) => take(&mut arrays, decl, data, samples, origin)?,
            None if decl.source == ArraySource::Reasons => {
                return Err(Error::input(origin.display(), "no array 'reasons'"))
            }
            None => {}
        }
    }
    Ok(arrays)
}

fn read_npy_arrays(dir: &Path, grid: &GridSpec) -> Result<MapArrays, Error> {
    let shape = [grid.nz() as usize, grid.ny() as usize, grid.nx() as usize];
    read_arrays(grid, dir, |name| {
        let path = dir.join(format!("{name}.npy"));
        if !path.exists() {
            return Ok(None);
        }
        let array = read_npy(&path)?;
        if array.shape != shape {
            return Err(Error::input(
                path.display(),
                format!(
                    "shape {:?}, but the summary's grid is {shape:?} (nz, ny, nx)",
                    array.shape
                ),
            ));
        }
        Ok(Some(array.data))
    })
}

fn read_vti_arrays(dir: &Path, grid: &GridSpec) -> Result<MapArrays, Error> {
    let path = dir.join("workspace.vti");
    let (frame, mut found) = read_vti(&path)?;
    let dims = grid.dims.map(|n| n as usize);
    if frame.dims != dims {
        return Err(Error::input(
            path.display(),
            format!("dims {:?}, but the summary's grid is {dims:?}", frame.dims),
        ));
    }
    read_arrays(grid, &path, |name| {
        Ok(found
            .iter()
            .position(|(array, _)| array == name)
            .map(|at| found.swap_remove(at).1))
    })
}
