// The robot's shapes in the 3D view (render_view3d.wgsl): capsules, capped cylinders and
// boxes, and where a ray meets them.

// Primitive in crates/gpu/src/render/robot.rs (layout-tested).
struct Primitive {
    // Capsule, cylinder: end a (xyz), radius (w). Box: centre (xyz), half extent along w.
    p0: vec4<f32>,
    // Capsule, cylinder: end b (xyz). Box: unit axis u (xyz), half extent along u (w).
    p1: vec4<f32>,
    // Box: unit axis v (xyz), half extent along v (w); w = u × v.
    p2: vec4<f32>,
    // rgb, and the kind in w: 0 capsule, 1 capped cylinder, 2 box.
    colour: vec4<f32>,
}

// A shape's t when the ray misses it: beyond everything.
const NO_HIT: f32 = 3.0e38;

// The ray parameter of the entry point (NO_HIT when none) and the unit normal there. The
// shape tests take a ray origin near the shape, so t may be negative.
struct Hit {
    t: f32,
    normal: vec3<f32>,
}

fn miss() -> Hit {
    return Hit(NO_HIT, vec3<f32>(0.0, 0.0, 0.0));
}

fn nearer(best: Hit, candidate: Hit) -> Hit {
    if (candidate.t < best.t) {
        return candidate;
    }
    return best;
}

fn hit_sphere(ro: vec3<f32>, rd: vec3<f32>, centre: vec3<f32>, radius: f32) -> Hit {
    let oc = ro - centre;
    let b = dot(oc, rd);
    let c = dot(oc, oc) - radius * radius;
    let h = b * b - c;
    if (h < 0.0) {
        return miss();
    }
    let t = -b - sqrt(h);
    return Hit(t, normalize(oc + t * rd));
}

// A rod of `radius` around pa..pb: a capsule (its ends rounded by spheres, so its side stops
// short of them) or, with `flat_ends`, a cylinder closed by two discs (its side reaching them).
fn hit_rod(
    ro: vec3<f32>,
    rd: vec3<f32>,
    pa: vec3<f32>,
    pb: vec3<f32>,
    radius: f32,
    flat_ends: bool,
) -> Hit {
    var best = miss();
    if (!flat_ends) {
        best = nearer(hit_sphere(ro, rd, pa, radius), hit_sphere(ro, rd, pb, radius));
    }
    let ba = pb - pa;
    let length_ba = length(ba);
    if (length_ba < 1e-4) {
        return best;
    }
    let axis = ba / length_ba;
    let oa = ro - pa;
    let along_rd = dot(axis, rd);
    let along_oa = dot(axis, oa);
    let k2 = 1.0 - along_rd * along_rd;
    if (k2 > 1e-6) {
        let k1 = dot(oa, rd) - along_oa * along_rd;
        let k0 = dot(oa, oa) - along_oa * along_oa - radius * radius;
        let h = k1 * k1 - k2 * k0;
        if (h >= 0.0) {
            let t = (-k1 - sqrt(h)) / k2;
            let y = along_oa + t * along_rd;
            // A capsule's side stops short of its ends, where the spheres are; a cylinder's
            // reaches them.
            let short_of_ends = y > 0.0 && y < length_ba;
            let to_ends = y >= 0.0 && y <= length_ba;
            if (select(short_of_ends, to_ends, flat_ends)) {
                best = nearer(best, Hit(t, normalize(oa + t * rd - axis * y)));
            }
        }
    }
    if (flat_ends && abs(along_rd) > 1e-6) {
        for (var cap = 0; cap < 2; cap++) {
            let height = f32(cap) * length_ba;
            let t = (height - along_oa) / along_rd;
            let radial = oa + t * rd - axis * height;
            if (dot(radial, radial) <= radius * radius) {
                best = nearer(best, Hit(t, axis * (2.0 * f32(cap) - 1.0)));
            }
        }
    }
    return best;
}

fn hit_box(ro: vec3<f32>, rd: vec3<f32>, shape: Primitive) -> Hit {
    let u = shape.p1.xyz;
    let v = shape.p2.xyz;
    let w = cross(u, v);
    let half_size = vec3<f32>(shape.p1.w, shape.p2.w, shape.p0.w);
    let offset = ro - shape.p0.xyz;
    let origin = vec3<f32>(dot(offset, u), dot(offset, v), dot(offset, w));
    let dir = vec3<f32>(dot(rd, u), dot(rd, v), dot(rd, w));
    let safe = select(dir, vec3<f32>(1e-8, 1e-8, 1e-8), abs(dir) < vec3<f32>(1e-8, 1e-8, 1e-8));
    let t0 = (-half_size - origin) / safe;
    let t1 = (half_size - origin) / safe;
    let t_low = min(t0, t1);
    let t_high = max(t0, t1);
    let t_near = max(max(t_low.x, t_low.y), t_low.z);
    let t_far = min(min(t_high.x, t_high.y), t_high.z);
    if (t_near > t_far) {
        return miss();
    }
    var normal = w * -sign(dir.z);
    if (t_near == t_low.x) {
        normal = u * -sign(dir.x);
    } else if (t_near == t_low.y) {
        normal = v * -sign(dir.y);
    }
    return Hit(t_near, normal);
}

fn hit_primitive(ro: vec3<f32>, rd: vec3<f32>, shape: Primitive) -> Hit {
    let kind = u32(shape.colour.w);
    // Start the ray level with the shape: from the far-away origin, f32 cancellation in the
    // quadratics would punch holes into thin rods.
    var centre = shape.p0.xyz;
    if (kind != 2u) {
        centre = 0.5 * (shape.p0.xyz + shape.p1.xyz);
    }
    let shift = dot(centre - ro, rd);
    let local_origin = ro + shift * rd;
    var hit = miss();
    if (kind < 2u) {
        // 0: a capsule, 1: a cylinder.
        hit = hit_rod(local_origin, rd, shape.p0.xyz, shape.p1.xyz, shape.p0.w, kind == 1u);
    } else {
        hit = hit_box(local_origin, rd, shape);
    }
    if (hit.t < NO_HIT) {
        hit.t += shift;
    }
    return hit;
}
