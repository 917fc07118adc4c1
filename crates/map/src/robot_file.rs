//! Robot files: what `--robot` names, a preset or a TOML file on disk.

use std::path::Path;

use deltaspace_model::{excerpt, Geometry, GeometryError, Model, EXCERPT_CHARS, PRESET_NAMES};

use crate::input::{read_capped, TOML_CAP};

/// The robot `spec` names (see [`resolve_robot`]) and its kinematic model; an error when it
/// cannot be assembled.
pub fn resolve_model(spec: &str) -> Result<(Geometry, Model), GeometryError> {
    let geometry = resolve_robot(spec)?;
    let model = Model::new(&geometry).map_err(|error| match Geometry::preset(spec) {
        Some(_) => error,
        None => in_file(spec, error),
    })?;
    Ok((geometry, model))
}

/// A robot file's error with the file it is in: a value out of range names only its field.
/// (A parse error and a read error name the file already.)
fn in_file(path: &str, error: GeometryError) -> GeometryError {
    match error {
        GeometryError::Parse { .. } | GeometryError::Read { .. } | GeometryError::InFile { .. } => {
            error
        }
        error => GeometryError::InFile {
            path: path.to_string(),
            error: Box::new(error),
        },
    }
}

/// A preset name, or a path to a robot TOML file (read up to [`TOML_CAP`] bytes: a larger
/// file, or an endless one such as /dev/zero, is refused).
pub fn resolve_robot(spec: &str) -> Result<Geometry, GeometryError> {
    if let Some(preset) = Geometry::preset(spec) {
        return Ok(preset);
    }
    let path = Path::new(spec);
    if !path.exists() {
        return Err(GeometryError::UnknownRobot {
            spec: excerpt(spec, 2 * EXCERPT_CHARS),
            presets: PRESET_NAMES.join(", "),
        });
    }
    let text = read_capped(path, TOML_CAP, "robot file").map_err(|err| GeometryError::Read {
        path: spec.to_string(),
        message: err.to_string(),
    })?;
    let mut geometry = Geometry::from_toml_str(&text, spec).map_err(|err| in_file(spec, err))?;
    if geometry.name().is_empty() {
        geometry.set_name(
            path.file_stem()
                .map(|stem| stem.to_string_lossy().into_owned())
                .unwrap_or_else(|| "robot".into()),
        );
    }
    Ok(geometry)
}
