//! The screen tiles of the 3D view: which robot shapes each can show, and which are drawn
//! at all. On llvmpipe a fragment shader pays for all of its code on every pixel (both
//! sides of each `if` run under a lane mask), so testing every ray against every shape
//! was most of the view's time (a pose figure alone took 2.5 s at 1200×900). With a mask
//! per tile the shader tests only the shapes a tile can see, and the tiles where neither a
//! shape nor the volume's box can show are not drawn: they keep the colour the target is
//! cleared to, the background.
//!
//! The camera is orthographic, so a ray meets a capsule exactly when its pixel lies within
//! the capsule's radius of the projected axis: the footprint is a 2-D stadium. A capped
//! cylinder lies inside the capsule of the same axis and radius, a box inside the screen
//! rectangle of its eight projected corners, and the volume's box inside the convex hull
//! of its corners. The tests are conservative (a margin of [`MARGIN_PX`]), so the shader
//! skips only shapes its rays would have missed and picks the same nearest one in the same
//! index order, and a tile left undrawn is one it would have filled with the background:
//! the drawn pixels do not change.

use glam::{DVec2, DVec3};

use super::camera::{box_corners, Camera};
use super::robot::Primitive;

/// Side of a screen tile, px of the drawn target.
pub const TILE_PX: u32 = 16;
/// Slack added to every footprint, px: far beyond the f32 error of the shader's tests.
const MARGIN_PX: f64 = 2.0;
/// u32 words per tile mask: room for `view3d::MAX_PRIMITIVES` (48) shapes.
pub const MASK_WORDS: usize = 2;

/// Per tile, row-major from the top-left, the bit set of the shapes it can show (bit `i`
/// of word `i / 32` for shape `i`) and whether it is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct TileMasks {
    pub columns: u32,
    pub rows: u32,
    pub masks: Vec<[u32; MASK_WORDS]>,
    pub drawn: Vec<bool>,
}

fn point(v: [f32; 4]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

/// What a shape covers on screen, px (x right, y down, as `Camera::project`).
enum Footprint {
    /// Points within `radius` of the segment `a`..`b`.
    Stadium { a: DVec2, b: DVec2, radius: f64 },
    /// The rectangle `low`..`high`.
    Rectangle { low: DVec2, high: DVec2 },
    /// The convex polygon of these corners, in the order of [`convex_hull`].
    Polygon(Vec<DVec2>),
}

impl Footprint {
    fn of(shape: &Primitive, camera: &Camera) -> Footprint {
        let project = |p: DVec3| DVec2::from(camera.project(p));
        if shape.colour[3] < 1.5 {
            // Kind 0 (capsule) or 1 (capped cylinder): its axis p0..p1, radius p0.w.
            return Footprint::Stadium {
                a: project(point(shape.p0)),
                b: project(point(shape.p1)),
                radius: shape.p0[3] as f64 * camera.px_per_mm,
            };
        }
        let centre = point(shape.p0);
        let (u, v) = (point(shape.p1), point(shape.p2));
        let w = u.cross(v);
        let half = [shape.p1[3] as f64, shape.p2[3] as f64, shape.p0[3] as f64];
        let mut low = DVec2::splat(f64::INFINITY);
        let mut high = DVec2::splat(f64::NEG_INFINITY);
        for corner in 0..8 {
            let sign = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
            let p = centre + u * sign(1) * half[0] + v * sign(2) * half[1] + w * sign(4) * half[2];
            let at = project(p);
            low = low.min(at);
            high = high.max(at);
        }
        Footprint::Rectangle { low, high }
    }

    /// The box `low`..`high` (mm) as the camera sees it.
    fn of_box(low: DVec3, high: DVec3, camera: &Camera) -> Footprint {
        let corners = box_corners(low, high).map(|p| DVec2::from(camera.project(p)));
        Footprint::Polygon(convex_hull(&corners))
    }

    /// The screen box around the footprint, px.
    fn bounds(&self) -> (DVec2, DVec2) {
        match self {
            Footprint::Stadium { a, b, radius } => (
                a.min(*b) - DVec2::splat(*radius),
                a.max(*b) + DVec2::splat(*radius),
            ),
            Footprint::Rectangle { low, high } => (*low, *high),
            Footprint::Polygon(corners) => corners.iter().fold(
                (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
                |(low, high), &p| (low.min(p), high.max(p)),
            ),
        }
    }

    /// Whether the footprint, grown by `slack` px, reaches the point `at`.
    fn reaches(&self, at: DVec2, slack: f64) -> bool {
        match self {
            Footprint::Stadium { a, b, radius } => segment_distance(at, *a, *b) <= radius + slack,
            Footprint::Rectangle { low, high } => {
                at.cmpge(*low - DVec2::splat(slack)).all()
                    && at.cmple(*high + DVec2::splat(slack)).all()
            }
            Footprint::Polygon(corners) => {
                let edges = || corners.iter().zip(corners.iter().cycle().skip(1));
                // Inside: on the inner side of every edge of the counter-clockwise hull.
                let inside =
                    corners.len() >= 3 && edges().all(|(&p, &q)| (q - p).perp_dot(at - p) >= 0.0);
                inside || edges().any(|(&p, &q)| segment_distance(at, p, q) <= slack)
            }
        }
    }
}

/// The distance from `at` to the segment `a`..`b`.
fn segment_distance(at: DVec2, a: DVec2, b: DVec2) -> f64 {
    let axis = b - a;
    let along = axis.length_squared();
    let s = if along > 0.0 {
        ((at - a).dot(axis) / along).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (at - (a + axis * s)).length()
}

/// The convex hull of `points` (Andrew's monotone chain), counter-clockwise: every turn
/// along it has a positive cross product.
fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let chain = |points: &mut dyn Iterator<Item = DVec2>| {
        let mut chain: Vec<DVec2> = Vec::new();
        for p in points {
            while let [.., a, b] = chain[..] {
                if (b - a).perp_dot(p - a) > 0.0 {
                    break;
                }
                chain.pop();
            }
            chain.push(p);
        }
        // Its last point starts the other chain.
        chain.pop();
        chain
    };
    let mut hull = chain(&mut sorted.iter().copied());
    hull.extend(chain(&mut sorted.iter().rev().copied()));
    hull
}

/// The tile masks of `shapes` and of the volume's box `volume` (mm, when one is drawn)
/// seen by `camera` (the camera of the drawn target).
pub fn tile_masks(
    shapes: &[Primitive],
    volume: Option<(DVec3, DVec3)>,
    camera: &Camera,
) -> TileMasks {
    let columns = camera.width.div_ceil(TILE_PX).max(1);
    let rows = camera.height.div_ceil(TILE_PX).max(1);
    let tiles = columns as usize * rows as usize;
    let mut masks = vec![[0u32; MASK_WORDS]; tiles];
    let mut drawn = vec![false; tiles];
    let tile = TILE_PX as f64;
    // Every point of a tile is within half its diagonal of its centre.
    let slack = 0.5 * tile * std::f64::consts::SQRT_2 + MARGIN_PX;
    // The tiles `footprint` can reach, each once.
    let reached = |footprint: &Footprint, mut visit: Box<dyn FnMut(usize) + '_>| {
        let (low, high) = footprint.bounds();
        let first = |v: f64| ((v - slack) / tile).floor().max(0.0);
        let last = |v: f64, count: u32| ((v + slack) / tile).floor().min(count as f64 - 1.0);
        let (x0, x1) = (first(low.x), last(high.x, columns));
        let (y0, y1) = (first(low.y), last(high.y, rows));
        if !(x0 <= x1 && y0 <= y1) {
            return;
        }
        for ty in y0 as u32..=y1 as u32 {
            for tx in x0 as u32..=x1 as u32 {
                let centre = DVec2::new((tx as f64 + 0.5) * tile, (ty as f64 + 0.5) * tile);
                if footprint.reaches(centre, slack) {
                    visit((ty * columns + tx) as usize);
                }
            }
        }
    };
    for (index, shape) in shapes.iter().enumerate().take(32 * MASK_WORDS) {
        reached(
            &Footprint::of(shape, camera),
            Box::new(|at| {
                masks[at][index / 32] |= 1 << (index % 32);
                drawn[at] = true;
            }),
        );
    }
    if let Some((low, high)) = volume {
        reached(
            &Footprint::of_box(low, high, camera),
            Box::new(|at| drawn[at] = true),
        );
    }
    TileMasks {
        columns,
        rows,
        masks,
        drawn,
    }
}

impl TileMasks {
    /// Every tile drawn, each with the first `shapes` shapes: no culling at all.
    pub fn everything(shapes: usize, camera: &Camera) -> TileMasks {
        let columns = camera.width.div_ceil(TILE_PX).max(1);
        let rows = camera.height.div_ceil(TILE_PX).max(1);
        let mut mask = [0u32; MASK_WORDS];
        for index in 0..shapes.min(32 * MASK_WORDS) {
            mask[index / 32] |= 1 << (index % 32);
        }
        let tiles = columns as usize * rows as usize;
        TileMasks {
            columns,
            rows,
            masks: vec![mask; tiles],
            drawn: vec![true; tiles],
        }
    }

    /// Triangles covering the drawn tiles of a `width`×`height` px target, two per run of
    /// drawn tiles along a row, as clip-space (x, y) corners. Their edges lie on pixel
    /// boundaries, so each pixel centre is covered once or not at all.
    pub fn triangles(&self, width: u32, height: u32) -> Vec<[f32; 2]> {
        let clip = |x: u32, y: u32| {
            let x = x.min(width) as f64 / width as f64 * 2.0 - 1.0;
            let y = 1.0 - y.min(height) as f64 / height as f64 * 2.0;
            [x as f32, y as f32]
        };
        let mut corners = Vec::new();
        for row in 0..self.rows {
            let line = &self.drawn[(row * self.columns) as usize..][..self.columns as usize];
            let mut column = 0;
            while column < self.columns {
                if !line[column as usize] {
                    column += 1;
                    continue;
                }
                let start = column;
                while column < self.columns && line[column as usize] {
                    column += 1;
                }
                let (x0, x1) = (start * TILE_PX, column * TILE_PX);
                let (y0, y1) = (row * TILE_PX, (row + 1) * TILE_PX);
                let (a, b, c, d) = (clip(x0, y0), clip(x1, y0), clip(x1, y1), clip(x0, y1));
                corners.extend_from_slice(&[a, b, c, a, c, d]);
            }
        }
        corners
    }
}

#[cfg(test)]
mod tests {
    use super::super::robot::{capsule, cuboid};
    use super::*;

    fn camera() -> Camera {
        Camera::fit(
            30.0,
            20.0,
            DVec3::splat(-100.0),
            DVec3::splat(100.0),
            320,
            240,
            10.0,
        )
    }

    fn has(masks: &TileMasks, at: (f64, f64), shape: usize) -> bool {
        let (tx, ty) = (at.0 as u32 / TILE_PX, at.1 as u32 / TILE_PX);
        masks.masks[(ty * masks.columns + tx) as usize][shape / 32] & (1 << (shape % 32)) != 0
    }

    #[test]
    fn a_tile_holds_the_shapes_over_it_and_only_those() {
        let camera = camera();
        let shapes = [
            capsule(DVec3::new(-80.0, 0.0, 0.0), DVec3::ZERO, 5.0, [1.0; 3]),
            cuboid(
                DVec3::new(60.0, 60.0, 60.0),
                DVec3::X,
                DVec3::Y,
                [5.0; 3],
                [1.0; 3],
            ),
        ];
        let masks = tile_masks(&shapes, None, &camera);
        assert_eq!((masks.columns, masks.rows), (20, 15));
        let rod_middle = camera.project(DVec3::new(-40.0, 0.0, 0.0));
        let box_centre = camera.project(DVec3::new(60.0, 60.0, 60.0));
        assert!(has(&masks, rod_middle, 0) && !has(&masks, rod_middle, 1));
        assert!(has(&masks, box_centre, 1) && !has(&masks, box_centre, 0));
        // A corner far from both holds neither: the masks do cull, and it is not drawn.
        assert_eq!(masks.masks[0], [0, 0]);
        assert!(!masks.drawn[0] && masks.drawn.iter().any(|&d| d));
    }

    #[test]
    fn the_volume_box_is_drawn_where_it_shows() {
        let camera = camera();
        let (low, high) = (DVec3::splat(-50.0), DVec3::splat(50.0));
        let masks = tile_masks(&[], Some((low, high)), &camera);
        let footprint = Footprint::of_box(low, high, &camera);
        let Footprint::Polygon(corners) = &footprint else {
            panic!("a box projects to a polygon");
        };
        assert_eq!(corners.len(), 6, "a box seen obliquely is a hexagon");
        let mut inside = 0;
        for y in 0..camera.height {
            for x in 0..camera.width {
                let at = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let tile = ((y / TILE_PX) * masks.columns + x / TILE_PX) as usize;
                if footprint.reaches(at, 0.0) {
                    inside += 1;
                    assert!(masks.drawn[tile], "pixel {x}, {y}");
                }
            }
        }
        assert!(inside > 1000 && masks.drawn.iter().any(|&d| !d));
        // Two triangles per run of drawn tiles, inside clip space.
        let corners = masks.triangles(camera.width, camera.height);
        assert_eq!(corners.len() % 6, 0);
        assert!(corners
            .iter()
            .all(|c| c.iter().all(|v| (-1.0..=1.0).contains(v))));
    }

    #[test]
    fn every_pixel_a_capsule_covers_has_it_in_its_tile() {
        let camera = camera();
        let (a, b) = (
            DVec3::new(-70.0, 20.0, -30.0),
            DVec3::new(50.0, -40.0, 80.0),
        );
        let radius = 6.0;
        let masks = tile_masks(&[capsule(a, b, radius, [1.0; 3])], None, &camera);
        let (pa, pb) = (
            DVec2::from(camera.project(a)),
            DVec2::from(camera.project(b)),
        );
        let footprint = Footprint::Stadium {
            a: pa,
            b: pb,
            radius: radius * camera.px_per_mm,
        };
        let mut covered = 0;
        for y in 0..camera.height {
            for x in 0..camera.width {
                let at = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                if footprint.reaches(at, 0.0) {
                    covered += 1;
                    assert!(has(&masks, (at.x, at.y), 0), "pixel {x}, {y}");
                }
            }
        }
        assert!(covered > 100, "the capsule covers {covered} px");
    }
}
