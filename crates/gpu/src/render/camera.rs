//! The orthographic camera of the 3D views, set by azimuth and elevation. The shader and
//! the axis overlay both project with [`Camera`], so ticks land on the drawn geometry.

use glam::DVec3;

/// An orthographic camera looking at `look_at` along `forward`, `px_per_mm` on screen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub right: DVec3,
    pub up: DVec3,
    pub forward: DVec3,
    /// The point drawn at the centre of the view, mm.
    pub look_at: DVec3,
    pub px_per_mm: f64,
    /// View size, px.
    pub width: u32,
    pub height: u32,
    /// How far before `look_at` the rays start, mm (beyond everything drawn).
    pub depth_mm: f64,
}

/// The camera axes for azimuth `azimuth_deg` (about +z, from +x) and elevation
/// `elevation_deg` above the horizontal. "Above" is −z: the frame's z points down, so a
/// positive elevation looks down on the robot from the side of its base.
pub fn orbit(azimuth_deg: f64, elevation_deg: f64) -> (DVec3, DVec3, DVec3) {
    let (azimuth, elevation) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
    let toward_camera = DVec3::new(
        elevation.cos() * azimuth.cos(),
        elevation.cos() * azimuth.sin(),
        -elevation.sin(),
    );
    let forward = -toward_camera;
    let world_up = DVec3::NEG_Z;
    let mut right = forward.cross(world_up);
    if right.length() < 1e-9 {
        // Straight down or up: keep the azimuth's meaning for the screen's right.
        right = DVec3::new(-azimuth.sin(), azimuth.cos(), 0.0);
    }
    let right = right.normalize();
    let up = right.cross(forward).normalize();
    (right, up, forward)
}

impl Camera {
    /// Fits the box [`low`, `high`] into `width`×`height` px with `margin_px` on every side.
    pub fn fit(
        azimuth_deg: f64,
        elevation_deg: f64,
        low: DVec3,
        high: DVec3,
        width: u32,
        height: u32,
        margin_px: f64,
    ) -> Camera {
        let (right, up, forward) = orbit(azimuth_deg, elevation_deg);
        let centre = 0.5 * (low + high);
        let (mut min_x, mut max_x, mut min_y, mut max_y) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for corner in box_corners(low, high) {
            let d = corner - centre;
            min_x = min_x.min(d.dot(right));
            max_x = max_x.max(d.dot(right));
            min_y = min_y.min(d.dot(up));
            max_y = max_y.max(d.dot(up));
        }
        let usable_w = (width as f64 - 2.0 * margin_px).max(1.0);
        let usable_h = (height as f64 - 2.0 * margin_px).max(1.0);
        let px_per_mm =
            (usable_w / (max_x - min_x).max(1e-6)).min(usable_h / (max_y - min_y).max(1e-6));
        let look_at = centre + right * 0.5 * (min_x + max_x) + up * 0.5 * (min_y + max_y);
        Camera {
            right,
            up,
            forward,
            look_at,
            px_per_mm,
            width,
            height,
            depth_mm: (high - low).length() + 100.0,
        }
    }

    /// Pixel position of `p` in the view (x right, y down), as the shader draws it.
    pub fn project(&self, p: DVec3) -> (f64, f64) {
        let d = p - self.look_at;
        (
            0.5 * self.width as f64 + d.dot(self.right) * self.px_per_mm,
            0.5 * self.height as f64 - d.dot(self.up) * self.px_per_mm,
        )
    }

    /// The same camera drawing `factor` times as many pixels along each side.
    pub fn scaled(&self, factor: u32) -> Camera {
        Camera {
            px_per_mm: self.px_per_mm * factor as f64,
            width: self.width * factor,
            height: self.height * factor,
            ..*self
        }
    }
}

/// The eight corners of a box.
pub fn box_corners(low: DVec3, high: DVec3) -> [DVec3; 8] {
    std::array::from_fn(|index| {
        DVec3::new(
            if index & 1 == 0 { low.x } else { high.x },
            if index & 2 == 0 { low.y } else { high.y },
            if index & 4 == 0 { low.z } else { high.z },
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axes_are_orthonormal_and_up_is_minus_z() {
        for (azimuth, elevation) in [(30.0, 20.0), (200.0, -40.0), (0.0, 90.0), (10.0, -90.0)] {
            let (right, up, forward) = orbit(azimuth, elevation);
            for v in [right, up, forward] {
                assert!((v.length() - 1.0).abs() < 1e-12);
            }
            assert!(right.dot(up).abs() < 1e-12 && right.dot(forward).abs() < 1e-12);
            assert!(up.dot(forward).abs() < 1e-12);
            // Not mirrored: right × up points back toward the camera.
            assert!((right.cross(up) + forward).length() < 1e-12);
            if elevation.abs() < 90.0 {
                assert!(up.z < 0.0, "the base (z = 0) is drawn above the workspace");
            }
        }
    }

    #[test]
    fn fit_keeps_the_box_inside_the_margins() {
        let (low, high) = (
            DVec3::new(-200.0, -250.0, -20.0),
            DVec3::new(200.0, 250.0, 500.0),
        );
        let camera = Camera::fit(30.0, 20.0, low, high, 800, 600, 20.0);
        let mut touches = false;
        for corner in box_corners(low, high) {
            let (x, y) = camera.project(corner);
            assert!((19.999..=780.001).contains(&x) && (19.999..=580.001).contains(&y));
            touches |= (x - 20.0).abs() < 1e-6 || (y - 20.0).abs() < 1e-6;
        }
        assert!(touches, "the fit is tight on at least one side");
    }
}
