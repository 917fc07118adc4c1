// The 3D view: an orthographic camera ray-marches the reachable volume of a map (a 3-D
// texture) and intersects the robot, drawn as capsules, capped cylinders and boxes.
// The surface is shaded and coloured by the metric; robot parts hidden behind it show
// through faintly ("ghost"), so the platform inside the workspace stays visible.
#import render_common
#import render_shapes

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
    // Side of a tile of `tile_masks`, px of the target.
    tile_px: u32,
    // Texels along each side of a brick of `brick_marks`.
    brick_texels: u32,
    primitives: array<Primitive, 48>,
}

@group(0) @binding(0) var<uniform> camera: ViewParams;
// r: the surface field (0.5 on the surface, larger inside); g: metric (normalised) × raw
// occupancy; b: raw occupancy; a: the shading field, a more strongly smoothed surface
// field whose gradient is the surface normal. One texture, so that one sampling call
// serves the march, the bisection, the normal and the colour (see `fs_main`).
@group(0) @binding(2) var field_texture: texture_3d<f32>;
@group(0) @binding(3) var field_sampler: sampler;
// The reasons category of each texel (read unfiltered).
@group(0) @binding(4) var category_texture: texture_3d<u32>;
// Per brick of the volume, 1 where the surface can lie; the march skips the 0 bricks
// (src/render/bricks.rs).
@group(0) @binding(5) var brick_marks: texture_3d<u32>;
// Per screen tile, the bit set of the shapes its rays can hit (src/render/tiles.rs).
@group(0) @binding(6) var tile_masks: texture_2d<u32>;

// What `march` returns when the ray meets no surface.
const MISS: f32 = -1.0;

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

// The nearest shape the ray meets among those of its tile, in index order: the same one
// the test of every shape finds. `colour` is set to its base colour.
fn nearest_shape(
    ro: vec3<f32>,
    rd: vec3<f32>,
    tile: vec2<i32>,
    colour: ptr<function, vec3<f32>>,
) -> Hit {
    var robot = miss();
    let mask = textureLoad(tile_masks, tile, 0);
    var low_bits = mask.x;
    var high_bits = mask.y;
    // One loop over both words: llvmpipe runs a loop's body at least once (see fs_main).
    while ((low_bits | high_bits) != 0u) {
        var i = 0u;
        if (low_bits != 0u) {
            i = firstTrailingBit(low_bits);
            low_bits &= low_bits - 1u;
        } else {
            i = 32u + firstTrailingBit(high_bits);
            high_bits &= high_bits - 1u;
        }
        let shape = camera.primitives[i];
        let hit = hit_primitive(ro, rd, shape);
        if (hit.t < robot.t) {
            robot = hit;
            *colour = shape.colour.rgb;
        }
    }
    return robot;
}

// Where the ray is inside the box that holds the surface, before `t_limit`: (enter, exit),
// enter ≥ exit when it misses the box or no volume is drawn.
fn march_span(ro: vec3<f32>, rd: vec3<f32>, t_limit: f32) -> vec2<f32> {
    if ((camera.flags & 1u) == 0u) {
        return vec2<f32>(0.0, 0.0);
    }
    let low = camera.march_min.xyz;
    let high = camera.march_max.xyz;
    let safe = select(rd, vec3<f32>(1e-8, 1e-8, 1e-8), abs(rd) < vec3<f32>(1e-8, 1e-8, 1e-8));
    let t0 = (low - ro) / safe;
    let t1 = (high - ro) / safe;
    let t_enter = max(max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z)), 0.0);
    let t_exit = min(min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z)), t_limit);
    return vec2<f32>(t_enter, t_exit);
}

// The ray's march samples, one march step apart from `t_enter`, up to `t_exit`.
struct March {
    t_enter: f32,
    t_exit: f32,
    step: f32,
    steps: u32,
}

fn march_t(march: March, i: u32) -> f32 {
    return min(march.t_enter + f32(i) * march.step, march.t_exit);
}

// The first march sample from `i` on that lies in a brick the surface can reach (bricks
// that cannot are stepped over, src/render/bricks.rs); past `march.steps` when none.
fn skip_empty_bricks(ro: vec3<f32>, rd: vec3<f32>, march: March, first: u32) -> u32 {
    let brick_mm = f32(camera.brick_texels) * camera.volume_min.w;
    let last_brick = vec3<i32>(textureDimensions(brick_marks)) - vec3<i32>(1, 1, 1);
    let safe = select(rd, vec3<f32>(1e-8, 1e-8, 1e-8), abs(rd) < vec3<f32>(1e-8, 1e-8, 1e-8));
    // An axis the ray runs parallel to has no far face.
    let parallel = abs(rd) < vec3<f32>(1e-8, 1e-8, 1e-8);
    var i = first;
    while (i <= march.steps) {
        let p = ro + march_t(march, i) * rd;
        let brick = clamp(
            vec3<i32>(floor((p - camera.volume_min.xyz) / brick_mm)),
            vec3<i32>(0, 0, 0),
            last_brick,
        );
        if (textureLoad(brick_marks, brick, 0).r != 0u) {
            break;
        }
        // On to the first sample past the brick's far face.
        let near_corner = camera.volume_min.xyz + vec3<f32>(brick) * brick_mm;
        let far_face = select(near_corner, near_corner + vec3<f32>(brick_mm), rd > vec3<f32>(0.0));
        let t_faces = select((far_face - ro) / safe, vec3<f32>(NO_HIT), parallel);
        let t_out = min(min(t_faces.x, t_faces.y), t_faces.z);
        i = max(i + 1u, u32(max(ceil((t_out - march.t_enter) / march.step), 0.0)));
    }
    return i;
}

// The reason of the unreachable space just outside the surface at `p`: the first
// unreachable texel out along the normal (near a rim the nearest may be reachable).
fn category_outside(p: vec3<f32>, normal: vec3<f32>) -> u32 {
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
        category = textureLoad(category_texture, nearest_texel, 0).r;
    }
    return category;
}

// The corners of the drawn tiles' triangles (src/render/tiles.rs), in clip space: the
// tiles where neither a shape nor the volume can show are not drawn.
@vertex
fn vs_tiles(@location(0) corner: vec2<f32>) -> @builtin(position) vec4<f32> {
    return vec4<f32>(corner, 0.0, 1.0);
}

// The stages of the volume loop in fs_main, in order.
const MARCHING: u32 = 0u;
const BISECTING: u32 = 1u;
const SHADING: u32 = 2u;
const DONE: u32 = 3u;
// Samples of the bisection, and of the shading stage: the field's gradient (±x, ±y, ±z)
// and the colour at the surface point.
const BISECTIONS: u32 = 8u;
const SHADING_SAMPLES: u32 = 7u;

// The 3D view. llvmpipe runs both sides of every `if` under a lane mask, costs included,
// and a loop's body at least once; only a loop's further passes are skipped once no lane
// needs them. So every texture sample of the volume is the one call in a single loop that
// steps through the stages (march, bisection, normal, colour): a pixel pays for the passes
// its rays need, not for every sample written in the shader. The samples taken and the
// arithmetic on them are those of a march, a bisection and a gradient written out apart.
@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let sx = (frag.x - 0.5 * camera.size_px.x) / camera.px_per_mm;
    let sy = (0.5 * camera.size_px.y - frag.y) / camera.px_per_mm;
    let rd = camera.forward.xyz;
    let ro = camera.look_at.xyz + camera.right.xyz * sx + camera.up.xyz * sy - rd * camera.look_at.w;

    var robot_base = vec3<f32>(0.0, 0.0, 0.0);
    let tile = vec2<i32>(frag.xy) / i32(camera.tile_px);
    let robot = nearest_shape(ro, rd, tile, &robot_base);
    let robot_hit = robot.t < NO_HIT;

    // The volume: the first crossing of the surface field's 0.5 level along the ray inside
    // the box that holds the surface, before the robot (what lies behind it is hidden): the
    // first march sample that reaches the level, refined by bisection from the one before.
    let span = march_span(ro, rd, robot.t);
    var march = March(span.x, span.y, camera.volume_dims.w, 0u);
    var stage = DONE;
    if (march.t_enter < march.t_exit) {
        stage = MARCHING;
        march.steps = min(u32(ceil((march.t_exit - march.t_enter) / march.step)), 8192u);
    }
    var i = 0u;
    var k = 0u;
    var outside = 0.0;
    var inside = 0.0;
    var surface_t = MISS;
    var p = vec3<f32>(0.0, 0.0, 0.0);
    let h = 1.5 * camera.volume_min.w;
    var plus = vec3<f32>(0.0, 0.0, 0.0);
    var minus = vec3<f32>(0.0, 0.0, 0.0);
    var value = vec4<f32>(0.0, 0.0, 0.0, 0.0);
    while (stage != DONE) {
        // Where this pass samples.
        var at = vec3<f32>(0.0, 0.0, 0.0);
        if (stage == MARCHING) {
            i = skip_empty_bricks(ro, rd, march, i);
            if (i > march.steps) {
                break;
            }
            at = ro + march_t(march, i) * rd;
        } else if (stage == BISECTING) {
            at = ro + (0.5 * (outside + inside)) * rd;
        } else {
            let axis = k / 2u;
            var offset = vec3<f32>(0.0, 0.0, 0.0);
            if (k < 6u) {
                offset[axis] = h;
            }
            at = select(p + offset, p - offset, k % 2u == 1u);
        }
        let texel = textureSampleLevel(field_texture, field_sampler, texture_coordinates(at), 0.0);
        if (stage == MARCHING) {
            if (texel.r >= 0.5) {
                if (i == 0u) {
                    surface_t = march.t_enter;
                    p = ro + surface_t * rd;
                    stage = SHADING;
                } else {
                    outside = march_t(march, i - 1u);
                    inside = march_t(march, i);
                    stage = BISECTING;
                }
            } else {
                i++;
            }
        } else if (stage == BISECTING) {
            let middle = 0.5 * (outside + inside);
            if (texel.r >= 0.5) {
                inside = middle;
            } else {
                outside = middle;
            }
            k++;
            if (k == BISECTIONS) {
                surface_t = inside;
                p = ro + surface_t * rd;
                k = 0u;
                stage = SHADING;
            }
        } else {
            let axis = k / 2u;
            if (k == 6u) {
                value = texel;
            } else if (k % 2u == 0u) {
                plus[axis] = texel.a;
            } else {
                minus[axis] = texel.a;
            }
            k++;
            if (k == SHADING_SAMPLES) {
                stage = DONE;
            }
        }
    }

    var colour = camera.background.rgb;
    var robot_colour = vec3<f32>(0.0, 0.0, 0.0);
    if (robot_hit) {
        robot_colour = shade(robot_base, robot.normal, rd);
    }
    if (surface_t > 0.0) {
        let gradient = plus - minus;
        var normal = -rd;
        if (length(gradient) > 1e-6) {
            normal = -normalize(gradient);
        }
        var base = colormap(value.g / max(value.b, 1e-3));
        if ((camera.flags & 2u) != 0u) {
            base = category_colour(category_outside(p, normal));
        }
        colour = shade(base, normal, rd);
        if (robot_hit) {
            colour = mix(colour, robot_colour, camera.ghost);
        }
    } else if (robot_hit) {
        colour = robot_colour;
    }
    return vec4<f32>(colour, 1.0);
}
