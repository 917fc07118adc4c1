//! A map folder written by `deltaspace map`, read back for `deltaspace render`: the grid and
//! facts from summary.json, the robot from robot.toml, the arrays from the .npy files (or,
//! without them, from workspace.vti).

use std::path::Path;

use super::facts::MapFacts;
use crate::errors::CommandError;
use crate::export::{read_npy, read_vti, OwnedArray};
use crate::geometry::Geometry;
use crate::grid::GridSpec;
use crate::kinematics::Model;
use crate::workspace::MapArrays;

/// A saved map, ready to draw.
pub struct SavedMap {
    pub grid: GridSpec,
    pub arrays: MapArrays,
    pub facts: MapFacts,
    pub model: Model,
}

const F32_ARRAYS: [&str; 5] = ["lci", "sigma_max", "t1", "t2", "ball_joint_deg"];

/// Loads the map folder `dir`.
pub fn load(dir: &Path) -> Result<SavedMap, CommandError> {
    let summary_path = dir.join("summary.json");
    let origin = summary_path.display().to_string();
    let text = std::fs::read_to_string(&summary_path).map_err(|err| {
        CommandError::input(
            &origin,
            format!("{err}; expected a folder written by `deltaspace map --out DIR`"),
        )
    })?;
    let summary: serde_json::Value =
        serde_json::from_str(&text).map_err(|err| CommandError::input(&origin, err))?;
    let facts = MapFacts::from_json(&summary, &origin)?;
    let bounds: [f64; 6] = summary
        .get("box_mm")
        .and_then(|v| serde_json::from_value(v.clone()).ok())
        .ok_or_else(|| CommandError::input(&origin, "summary has no valid 'box_mm'"))?;
    let dims: [u32; 3] = summary
        .get("dims")
        .and_then(|v| serde_json::from_value(v.clone()).ok())
        .ok_or_else(|| CommandError::input(&origin, "summary has no valid 'dims'"))?;
    let grid = GridSpec::from_box(bounds, facts.step_mm)?;
    if grid.dims != dims {
        return Err(CommandError::input(
            &origin,
            format!(
                "dims {dims:?} do not match box_mm and step_mm (which give {:?})",
                grid.dims
            ),
        ));
    }
    let robot_path = dir.join("robot.toml");
    let geometry = Geometry::resolve(&robot_path.display().to_string())?;
    let model = Model::new(&geometry)?;
    let arrays = if dir.join("reasons.npy").exists() {
        read_npy_arrays(dir, &grid)?
    } else if dir.join("workspace.vti").exists() {
        read_vti_arrays(dir, &grid)?
    } else {
        return Err(CommandError::input(
            dir.display(),
            "no per-sample arrays (reasons.npy or workspace.vti): was the map made with \
             --summary-only? Run `deltaspace map --out DIR` without it",
        ));
    };
    Ok(SavedMap {
        grid,
        arrays,
        facts,
        model,
    })
}

fn wrong_type(path: &Path, want: &str) -> CommandError {
    CommandError::input(path.display(), format!("expected {want} samples"))
}

fn read_npy_arrays(dir: &Path, grid: &GridSpec) -> Result<MapArrays, CommandError> {
    let shape = [grid.nz() as usize, grid.ny() as usize, grid.nx() as usize];
    let read = |name: &str| -> Result<OwnedArray, CommandError> {
        let path = dir.join(format!("{name}.npy"));
        let array = read_npy(&path)?;
        if array.shape != shape {
            return Err(CommandError::input(
                path.display(),
                format!(
                    "shape {:?}, but the summary's grid is {shape:?} (nz, ny, nx)",
                    array.shape
                ),
            ));
        }
        Ok(array.data)
    };
    let OwnedArray::U16(reasons) = read("reasons")? else {
        return Err(wrong_type(&dir.join("reasons.npy"), "<u2 (uint16)"));
    };
    let mut floats = Vec::new();
    for name in F32_ARRAYS {
        let OwnedArray::F32(values) = read(name)? else {
            return Err(wrong_type(
                &dir.join(format!("{name}.npy")),
                "<f4 (float32)",
            ));
        };
        floats.push(values);
    }
    Ok(assemble(reasons, floats))
}

fn read_vti_arrays(dir: &Path, grid: &GridSpec) -> Result<MapArrays, CommandError> {
    let path = dir.join("workspace.vti");
    let (frame, arrays) = read_vti(&path)?;
    let dims = grid.dims.map(|n| n as usize);
    if frame.dims != dims {
        return Err(CommandError::input(
            path.display(),
            format!("dims {:?}, but the summary's grid is {dims:?}", frame.dims),
        ));
    }
    let take = |name: &str| {
        arrays
            .iter()
            .position(|(found, _)| found == name)
            .map(|at| arrays[at].1.clone())
            .ok_or_else(|| CommandError::input(path.display(), format!("no point array '{name}'")))
    };
    let OwnedArray::U16(reasons) = take("reasons")? else {
        return Err(wrong_type(&path, "UInt16 reasons"));
    };
    let mut floats = Vec::new();
    for name in F32_ARRAYS {
        let OwnedArray::F32(values) = take(name)? else {
            return Err(wrong_type(&path, "Float32"));
        };
        floats.push(values);
    }
    Ok(assemble(reasons, floats))
}

/// `floats` in the order of [`F32_ARRAYS`]; any other field of [`MapArrays`] stays empty.
fn assemble(reasons: Vec<u16>, floats: Vec<Vec<f32>>) -> MapArrays {
    let mut arrays = MapArrays {
        reasons,
        ..Default::default()
    };
    let slots = [
        &mut arrays.lci,
        &mut arrays.sigma_max,
        &mut arrays.t1,
        &mut arrays.t2,
        &mut arrays.ball_joint_deg,
    ];
    for (slot, values) in slots.into_iter().zip(floats) {
        *slot = values;
    }
    arrays
}
