// The intersection of three spheres of one radius, the root on the side of +z (z points
// down, to the platform): the forward kinematics of every architecture, written once. `scale`
// is the robot's length scale: f32 resolves lengths to about 1e-7 of it, so centres closer
// than 1e-6 of it (or collinear within that) are degenerate.
#import constants

struct SphereHit {
    status: u32,
    p: vec3<f32>,
}

fn three_spheres(c0: vec3<f32>, c1: vec3<f32>, c2: vec3<f32>, radius: f32, scale: f32) -> SphereHit {
    var hit: SphereHit;
    hit.status = FK_OK;
    hit.p = vec3<f32>(0.0);
    let e21 = c1 - c0;
    let d = length(e21);
    let e31 = c2 - c0;
    let ex = e21 / d;
    let i = dot(ex, e31);
    let ey_raw = e31 - i * ex;
    let j = length(ey_raw);
    if (d <= 1e-6 * scale || j <= 1e-6 * scale) {
        hit.status = FK_DEGENERATE;
        return hit;
    }
    let ey = ey_raw / j;
    let ez = cross(ex, ey);
    // Equal radii: the radical plane of spheres 1 and 2 is x = d/2.
    let x = 0.5 * d;
    let y = (i * i + j * j) / (2.0 * j) - (i / j) * x;
    let height_squared = radius * radius - x * x - y * y;
    if (height_squared < 0.0) {
        hit.status = FK_NO_INTERSECTION;
        return hit;
    }
    let down = select(-ez, ez, ez.z >= 0.0);
    hit.p = c0 + x * ex + y * ey + sqrt(height_squared) * down;
    return hit;
}
