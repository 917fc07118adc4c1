// The 3D view: an orthographic camera ray-marches the reachable volume of a map (a 3-D
// texture) and intersects the robot, drawn as capsules, capped cylinders and boxes.
// The surface is shaded and coloured by the metric; robot parts hidden behind it show
// through faintly ("ghost"), so the platform inside the workspace stays visible.
#import render_common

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

// ViewParams in crates/gpu/src/render/view3d.rs (layout-tested).
struct ViewParams {
    size_px: vec2<f32>,
    px_per_mm: f32,
    // Bit 0: draw the volume; bit 1: colour its surface by the reasons category.
    flags: u32,
    // The point at the centre of the target, mm (xyz); w: how far before it rays start.
    look_at: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    forward: vec4<f32>,
    // Unit direction toward the key light.
    light: vec4<f32>,
    // Position of texel (0, 0, 0), mm (xyz); w: the grid step between texels, mm.
    volume_min: vec4<f32>,
    // Texels along x, y, z (xyz); w: the march step, mm.
    volume_dims: vec4<f32>,
    // The box that holds every texel of the surface, mm: rays march only inside it.
    march_min: vec4<f32>,
    march_max: vec4<f32>,
    background: vec4<f32>,
    // How much of a robot part behind the surface shows through, 0 … 1.
    ghost: f32,
    primitive_count: u32,
    pad0: u32,
    pad1: u32,
    primitives: array<Primitive, 48>,
}

@group(0) @binding(0) var<uniform> camera: ViewParams;
// r: the surface field (0.5 on the surface, larger inside); g: metric (normalised) × raw
// occupancy; b: raw occupancy;
// a: reasons category (read unfiltered).
@group(0) @binding(2) var field_texture: texture_3d<f32>;
@group(0) @binding(3) var field_sampler: sampler;
// A more strongly smoothed surface field: its gradient is the surface normal.
@group(0) @binding(4) var shading_texture: texture_3d<f32>;

// What `march` returns when the ray meets no surface.
const MISS: f32 = -1.0;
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

fn shade(base: vec3<f32>, normal: vec3<f32>, rd: vec3<f32>) -> vec3<f32> {
    var n = normal;
    if (dot(n, rd) > 0.0) {
        n = -n;
    }
    let key = max(dot(n, camera.light.xyz), 0.0);
    let head = max(dot(n, -rd), 0.0);
    let halfway = normalize(camera.light.xyz - rd);
    let specular = 0.15 * pow(max(dot(n, halfway), 1e-4), 40.0);
    return base * (0.30 + 0.45 * key + 0.30 * head) + vec3<f32>(specular, specular, specular);
}

fn texture_coordinates(p: vec3<f32>) -> vec3<f32> {
    return ((p - camera.volume_min.xyz) / camera.volume_min.w + vec3<f32>(0.5, 0.5, 0.5))
        / camera.volume_dims.xyz;
}

fn field_at(p: vec3<f32>) -> vec4<f32> {
    return textureSampleLevel(field_texture, field_sampler, texture_coordinates(p), 0.0);
}

fn shading_at(p: vec3<f32>) -> f32 {
    return textureSampleLevel(shading_texture, field_sampler, texture_coordinates(p), 0.0).r;
}

// The first crossing of the occupancy's 0.5 level along the ray inside the volume's box,
// before `t_limit` (what lies behind the robot is hidden anyway).
fn march(ro: vec3<f32>, rd: vec3<f32>, t_limit: f32) -> f32 {
    let low = camera.march_min.xyz;
    let high = camera.march_max.xyz;
    let safe = select(rd, vec3<f32>(1e-8, 1e-8, 1e-8), abs(rd) < vec3<f32>(1e-8, 1e-8, 1e-8));
    let t0 = (low - ro) / safe;
    let t1 = (high - ro) / safe;
    let t_enter = max(max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z)), 0.0);
    let t_exit = min(min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z)), t_limit);
    if (t_enter >= t_exit) {
        return MISS;
    }
    let march_step = camera.volume_dims.w;
    let steps = min(u32(ceil((t_exit - t_enter) / march_step)), 8192u);
    var previous = t_enter;
    if (field_at(ro + t_enter * rd).r >= 0.5) {
        return t_enter;
    }
    for (var i = 1u; i <= steps; i++) {
        let t = min(t_enter + f32(i) * march_step, t_exit);
        if (field_at(ro + t * rd).r >= 0.5) {
            var outside = previous;
            var inside = t;
            for (var k = 0; k < 8; k++) {
                let middle = 0.5 * (outside + inside);
                if (field_at(ro + middle * rd).r >= 0.5) {
                    inside = middle;
                } else {
                    outside = middle;
                }
            }
            return inside;
        }
        previous = t;
    }
    return MISS;
}

fn surface_colour(p: vec3<f32>, normal: vec3<f32>) -> vec3<f32> {
    if ((camera.flags & 2u) != 0u) {
        // The reason of the unreachable space just outside the surface: the first
        // unreachable texel out along the normal (near a rim the nearest may be reachable).
        let last = vec3<i32>(camera.volume_dims.xyz) - vec3<i32>(1, 1, 1);
        var category = 0u;
        for (var k = 1; k <= 4 && category == 0u; k++) {
            let outside = p + normal * (0.7 * f32(k)) * camera.volume_min.w;
            let index = (outside - camera.volume_min.xyz) / camera.volume_min.w;
            let nearest_texel = clamp(
                vec3<i32>(floor(index + vec3<f32>(0.5, 0.5, 0.5))),
                vec3<i32>(0, 0, 0),
                last,
            );
            category = u32(round(textureLoad(field_texture, nearest_texel, 0).a));
        }
        return category_colour(category);
    }
    let value = field_at(p);
    return colormap(value.g / max(value.b, 1e-3));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let sx = (frag.x - 0.5 * camera.size_px.x) / camera.px_per_mm;
    let sy = (0.5 * camera.size_px.y - frag.y) / camera.px_per_mm;
    let rd = camera.forward.xyz;
    let ro = camera.look_at.xyz + camera.right.xyz * sx + camera.up.xyz * sy - rd * camera.look_at.w;

    var robot = miss();
    var robot_base = vec3<f32>(0.0, 0.0, 0.0);
    for (var i = 0u; i < camera.primitive_count; i++) {
        let shape = camera.primitives[i];
        let hit = hit_primitive(ro, rd, shape);
        if (hit.t < robot.t) {
            robot = hit;
            robot_base = shape.colour.rgb;
        }
    }
    let robot_hit = robot.t < NO_HIT;
    var surface_t = MISS;
    if ((camera.flags & 1u) != 0u) {
        surface_t = march(ro, rd, robot.t);
    }

    var colour = camera.background.rgb;
    var robot_colour = vec3<f32>(0.0, 0.0, 0.0);
    if (robot_hit) {
        robot_colour = shade(robot_base, robot.normal, rd);
    }
    if (surface_t > 0.0) {
        let p = ro + surface_t * rd;
        let h = 1.5 * camera.volume_min.w;
        let gradient = vec3<f32>(
            shading_at(p + vec3<f32>(h, 0.0, 0.0)) - shading_at(p - vec3<f32>(h, 0.0, 0.0)),
            shading_at(p + vec3<f32>(0.0, h, 0.0)) - shading_at(p - vec3<f32>(0.0, h, 0.0)),
            shading_at(p + vec3<f32>(0.0, 0.0, h)) - shading_at(p - vec3<f32>(0.0, 0.0, h)),
        );
        var normal = -rd;
        if (length(gradient) > 1e-6) {
            normal = -normalize(gradient);
        }
        colour = shade(surface_colour(p, normal), normal, rd);
        if (robot_hit) {
            colour = mix(colour, robot_colour, camera.ghost);
        }
    } else if (robot_hit) {
        colour = robot_colour;
    }
    return vec4<f32>(colour, 1.0);
}
