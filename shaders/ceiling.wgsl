// Compute ceiling of `deltaspace bench`: four independent FMA chains on vec4 per
// invocation, ITERATIONS deep. Flops per invocation = ITERATIONS · 4 chains · 4 lanes · 2.
// Keep ITERATIONS in sync with CEILING_ITERATIONS in src/gpu/ceiling.rs.

const ITERATIONS: u32 = 1024u;

@group(0) @binding(0) var<storage, read_write> sink: array<vec4<f32>>;

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let seed = f32(gid.x) * 1e-6;
    var a = vec4<f32>(seed, seed + 1.0, seed + 2.0, seed + 3.0);
    var b = a + vec4<f32>(0.5);
    var c = a + vec4<f32>(0.25);
    var d = a + vec4<f32>(0.75);
    let m = vec4<f32>(0.9999);
    let k = vec4<f32>(1e-4);
    for (var i = 0u; i < ITERATIONS; i++) {
        a = fma(a, m, k);
        b = fma(b, m, k);
        c = fma(c, m, k);
        d = fma(d, m, k);
    }
    // Stored so that nothing is optimised away.
    sink[gid.x] = a + b + c + d;
}
