//! The map folder: what `deltaspace map` writes (summary.json, layers.csv, robot.toml and,
//! for a full map, workspace.vti and one .npy per array), and its reader for `deltaspace
//! render`: the summary, the robot and the arrays (from the .npy files or, without them,
//! from workspace.vti).

use std::path::Path;

use deltaspace_model::{Geometry, GridSpec, Model};

use crate::export::{
    read_npy, read_vti, write_npy, write_vti, ArrayData, GridFrame, NamedArray, OwnedArray,
};
use crate::{write_atomic, Error, MapArrays, Summary, WorkspaceMap};

/// A saved map, ready to draw.
pub struct SavedMap {
    pub grid: GridSpec,
    pub arrays: MapArrays,
    pub summary: Summary,
    pub model: Model,
}

const F32_ARRAYS: [&str; 5] = ["lci", "sigma_max", "t1", "t2", "ball_joint_deg"];

/// summary.json, layers.csv and, for a full map, workspace.vti and one .npy per array.
pub fn write(
    out: &Path,
    map: &WorkspaceMap,
    summary: &Summary,
    geometry: &Geometry,
) -> Result<(), Error> {
    let json = serde_json::to_string_pretty(summary).expect("plain JSON");
    write_atomic(&out.join("summary.json"), |w| writeln!(w, "{json}"))?;
    let grid = &map.grid;
    write_atomic(&out.join("layers.csv"), |w| {
        writeln!(
            w,
            "k,z_mm,reachable,disc_diameter_mm,gci,near_type1,near_type2"
        )?;
        for (k, stats) in map.layers.iter().enumerate() {
            let disc = 2.0 * crate::disc_radius(stats, grid);
            let gci = if stats.reachable > 0 {
                stats.lci_sum / stats.reachable as f64
            } else {
                0.0
            };
            writeln!(
                w,
                "{k},{},{},{disc},{gci},{},{}",
                grid.layer_z(k as u32),
                stats.reachable,
                stats.near_type1,
                stats.near_type2
            )?;
        }
        Ok(())
    })?;
    if let Some(arrays) = &map.arrays {
        write_arrays(out, grid, arrays)?;
    }
    write_atomic(&out.join("robot.toml"), |w| {
        w.write_all(geometry.to_toml().as_bytes())
    })
}

/// workspace.vti and one .npy per array.
fn write_arrays(out: &Path, grid: &GridSpec, arrays: &MapArrays) -> Result<(), Error> {
    let dims = grid.dims.map(|n| n as usize);
    let reachable = arrays.reachable();
    let named = [
        NamedArray {
            name: "reachable",
            data: ArrayData::U8(&reachable),
        },
        NamedArray {
            name: "reasons",
            data: ArrayData::U16(&arrays.reasons),
        },
        NamedArray {
            name: "lci",
            data: ArrayData::F32(&arrays.lci),
        },
        NamedArray {
            name: "sigma_max",
            data: ArrayData::F32(&arrays.sigma_max),
        },
        NamedArray {
            name: "t1",
            data: ArrayData::F32(&arrays.t1),
        },
        NamedArray {
            name: "t2",
            data: ArrayData::F32(&arrays.t2),
        },
        NamedArray {
            name: "ball_joint_deg",
            data: ArrayData::F32(&arrays.ball_joint_deg),
        },
    ];
    for array in &named {
        write_npy(&out.join(format!("{}.npy", array.name)), dims, &array.data)?;
    }
    let frame = GridFrame {
        dims,
        origin: grid.origin,
        spacing: [grid.step; 3],
    };
    write_vti(&out.join("workspace.vti"), &frame, &named)
}

/// Loads the map folder `dir`.
pub fn load(dir: &Path) -> Result<SavedMap, Error> {
    let summary_path = dir.join("summary.json");
    let origin = summary_path.display().to_string();
    let text = std::fs::read_to_string(&summary_path).map_err(|err| {
        Error::input(
            &origin,
            format!("{err}; expected a folder written by `deltaspace map --out DIR`"),
        )
    })?;
    let summary: Summary = serde_json::from_str(&text).map_err(|err| Error::input(&origin, err))?;
    let dims = summary.dims;
    let grid = GridSpec::from_box(summary.box_mm, summary.step_mm)?;
    if grid.dims != dims {
        return Err(Error::input(
            &origin,
            format!(
                "dims {dims:?} do not match box_mm and step_mm (which give {:?})",
                grid.dims
            ),
        ));
    }
    let robot_path = dir.join("robot.toml");
    let geometry = crate::resolve_robot(&robot_path.display().to_string())?;
    let model = Model::new(&geometry)?;
    let arrays = if dir.join("reasons.npy").exists() {
        read_npy_arrays(dir, &grid)?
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

fn wrong_type(path: &Path, want: &str) -> Error {
    Error::input(path.display(), format!("expected {want} samples"))
}

fn read_npy_arrays(dir: &Path, grid: &GridSpec) -> Result<MapArrays, Error> {
    let shape = [grid.nz() as usize, grid.ny() as usize, grid.nx() as usize];
    let read = |name: &str| -> Result<OwnedArray, Error> {
        let path = dir.join(format!("{name}.npy"));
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

fn read_vti_arrays(dir: &Path, grid: &GridSpec) -> Result<MapArrays, Error> {
    let path = dir.join("workspace.vti");
    let (frame, arrays) = read_vti(&path)?;
    let dims = grid.dims.map(|n| n as usize);
    if frame.dims != dims {
        return Err(Error::input(
            path.display(),
            format!("dims {:?}, but the summary's grid is {dims:?}", frame.dims),
        ));
    }
    let take = |name: &str| {
        arrays
            .iter()
            .position(|(found, _)| found == name)
            .map(|at| arrays[at].1.clone())
            .ok_or_else(|| Error::input(path.display(), format!("no point array '{name}'")))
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
