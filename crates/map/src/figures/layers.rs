//! Which grid layers and planes the figures cut: the XY slices of `z` or of the summary's
//! widest disc and largest cylinder, and the centre planes.

use deltaspace_model::GridSpec;

use crate::{Error, Summary};

/// The index of the grid sample nearest to `mm` along `axis`, or `None` when `mm` lies
/// outside the grid by more than half a step.
pub fn nearest_index(grid: &GridSpec, axis: usize, mm: f64) -> Option<u32> {
    let position = (mm - grid.origin[axis]) / grid.step;
    let last = (grid.dims[axis] - 1) as f64;
    if !position.is_finite() || position < -0.5 || position > last + 0.5 {
        return None;
    }
    Some(position.round().clamp(0.0, last) as u32)
}

/// The z layer for `--z`, with an error that gives the grid's z range.
pub fn layer_for_z(grid: &GridSpec, z: f64) -> Result<u32, Error> {
    nearest_index(grid, 2, z).ok_or_else(|| {
        Error::input(
            "z",
            format!(
                "{z} mm is outside the map's z range [{}, {}] mm (layers every {} mm)",
                grid.origin[2],
                grid.layer_z(grid.nz() - 1),
                grid.step
            ),
        )
    })
}

/// The XY slices to draw: `--z` alone when given; else the widest disc's layer and the
/// mid-plane of the largest cylinder (when it is another layer), else the middle layer.
pub fn xy_layers(grid: &GridSpec, summary: &Summary, z: Option<f64>) -> Result<Vec<u32>, Error> {
    if let Some(z) = z {
        return Ok(vec![layer_for_z(grid, z)?]);
    }
    let mut layers = Vec::new();
    if let Some(k) = summary
        .reductions
        .max_disc_z_mm
        .and_then(|z| nearest_index(grid, 2, z))
    {
        layers.push(k);
    }
    if let Some(c) = summary.reductions.cylinder {
        if let Some(k) = nearest_index(grid, 2, 0.5 * (c.z_top_mm + c.z_bottom_mm)) {
            if !layers.contains(&k) {
                layers.push(k);
            }
        }
    }
    if layers.is_empty() {
        layers.push(grid.nz() / 2);
    }
    Ok(layers)
}

/// The index nearest to 0 mm along `axis` (x = 0 or y = 0), clamped into the grid.
pub fn centre_index(grid: &GridSpec, axis: usize) -> u32 {
    let position = (-grid.origin[axis] / grid.step).round();
    position.clamp(0.0, (grid.dims[axis] - 1) as f64) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> GridSpec {
        GridSpec::from_box([-10.0, 10.0, -10.0, 10.0, 300.0, 400.0], 2.0).unwrap()
    }

    #[test]
    fn z_snaps_to_a_layer_or_is_refused_with_the_range() {
        let grid = grid();
        assert_eq!(layer_for_z(&grid, 351.2).unwrap(), 26);
        assert_eq!(layer_for_z(&grid, 400.9).unwrap(), 50);
        let err = layer_for_z(&grid, 1000.0).unwrap_err().to_string();
        assert!(err.contains("[300, 400]") && err.starts_with("z:"), "{err}");
        assert!(layer_for_z(&grid, f64::NAN).is_err());
        assert_eq!(centre_index(&grid, 0), 5);
    }
}
