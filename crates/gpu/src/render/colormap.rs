//! The colours every figure uses, in one place: the viridis table (shared by the WGSL
//! shaders, which receive it in their uniforms, and by the Rust colorbar), the palette of the
//! `reasons` categories and the neutral grey of unreachable space.

use deltaspace_map::figures::CATEGORY_NAMES;

/// matplotlib's viridis (CC0, van der Walt & Smith), every 17th of its 256 entries: index i
/// holds entry 17·i, so the 16 entries are evenly spaced over [0, 1] and linear
/// interpolation between them stays within about one 8-bit step of the full table.
pub const VIRIDIS: [[f32; 3]; 16] = [
    [0.267004, 0.004874, 0.329415],
    [0.282656, 0.100196, 0.422160],
    [0.277134, 0.185228, 0.489898],
    [0.253935, 0.265254, 0.529983],
    [0.221989, 0.339161, 0.548752],
    [0.190631, 0.407061, 0.556089],
    [0.163625, 0.471133, 0.558148],
    [0.139147, 0.533812, 0.555298],
    [0.120565, 0.596422, 0.543611],
    [0.134692, 0.658636, 0.517649],
    [0.208030, 0.718701, 0.472873],
    [0.327796, 0.773980, 0.406640],
    [0.477504, 0.821444, 0.318195],
    [0.647257, 0.858400, 0.209861],
    [0.824940, 0.884720, 0.106217],
    [0.993248, 0.906157, 0.143936],
];

/// Unreachable space in every figure: a neutral grey, distinct from the white page.
pub const UNREACHABLE: [u8; 3] = [200, 200, 200];
/// The workspace boundary contour.
pub const BOUNDARY: [u8; 3] = [20, 20, 20];
/// The outline of near-singular regions (their inside is hatched in white).
pub const NEAR_SINGULAR: [u8; 3] = [220, 30, 90];
/// The usable-cylinder outline.
pub const CYLINDER: [u8; 3] = [255, 255, 255];
/// Rods of a leg that violates a limit.
pub const VIOLATION: [u8; 3] = [215, 25, 28];

/// The categories of the `reasons` metric, in drawing order: index = category.
pub const CATEGORIES: [(&str, [u8; 3]); 6] = [
    (CATEGORY_NAMES[0], [0, 158, 115]),
    (CATEGORY_NAMES[1], UNREACHABLE),
    (CATEGORY_NAMES[2], [230, 159, 0]),
    (CATEGORY_NAMES[3], [86, 180, 233]),
    (CATEGORY_NAMES[4], [204, 121, 167]),
    (CATEGORY_NAMES[5], [120, 80, 40]),
];

/// Linear interpolation in [`VIRIDIS`] at `t` (clamped to [0, 1]), components in [0, 1].
/// `shaders/render_common.wgsl` computes the same (`colormap`); keep the two in sync.
pub fn viridis(t: f64) -> [f64; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let low = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let frac = x - low as f64;
    let (a, b) = (VIRIDIS[low], VIRIDIS[low + 1]);
    std::array::from_fn(|c| a[c] as f64 + (b[c] as f64 - a[c] as f64) * frac)
}

/// [`viridis`] as 8-bit RGB, rounded as the GPU's unorm conversion does.
pub fn viridis_rgb(t: f64) -> [u8; 3] {
    viridis(t).map(to_unorm8)
}

/// Rounds a component in [0, 1] to 8 bits.
pub fn to_unorm8(value: f64) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The table as the std140-friendly vec4 array the shaders' uniforms hold.
pub fn viridis_uniform() -> [[f32; 4]; 16] {
    VIRIDIS.map(|[r, g, b]| [r, g, b, 1.0])
}

/// The category palette as vec4s (8 slots, the unused ones grey).
pub fn palette_uniform() -> [[f32; 4]; 8] {
    std::array::from_fn(|index| {
        let rgb = CATEGORIES.get(index).map_or(UNREACHABLE, |(_, rgb)| *rgb);
        rgba(rgb)
    })
}

/// An 8-bit colour as a vec4 in [0, 1].
pub fn rgba(rgb: [u8; 3]) -> [f32; 4] {
    [
        rgb[0] as f32 / 255.0,
        rgb[1] as f32 / 255.0,
        rgb[2] as f32 / 255.0,
        1.0,
    ]
}

#[cfg(test)]
/// True when `pixel` is (within `tolerance` per channel) some colour of the viridis ramp.
pub fn is_viridis(pixel: [u8; 3], tolerance: u8) -> bool {
    (0..=1020).any(|step| {
        let colour = viridis_rgb(step as f64 / 1020.0);
        colour
            .iter()
            .zip(pixel.iter())
            .all(|(a, b)| a.abs_diff(*b) <= tolerance)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ends_and_middle_are_viridis() {
        assert_eq!(viridis_rgb(0.0), [68, 1, 84]);
        assert_eq!(viridis_rgb(1.0), [253, 231, 37]);
        // matplotlib's viridis(0.5) is #21918c.
        let mid = viridis_rgb(0.5);
        for (got, want) in mid.iter().zip([0x21u8, 0x91, 0x8c]) {
            assert!(got.abs_diff(want) <= 2, "{mid:?}");
        }
    }

    #[test]
    fn grey_is_not_on_the_ramp() {
        assert!(!is_viridis(UNREACHABLE, 6));
        assert!(is_viridis(viridis_rgb(0.37), 0));
    }
}
