// Compute ceiling of `deltaspace bench`: four independent chains on vec4 per invocation,
// ITERATIONS deep. OP picks the chain's operation: 0 = FMA (the roofline's ceiling; flops per
// invocation = ITERATIONS · 4 chains · 4 lanes · 2), 1 = division, 2 = sqrt, 3 = inverseSqrt
// (one flop each, as the map kernels count them): what each costs against an FMA.
// ITERATIONS comes from crates/gpu/src/ceiling.rs (CEILING_ITERATIONS).

override OP: u32 = 0u;
// The adapter's SIMD lanes (crates/gpu/src/ceiling.rs; 0 on a GPU), added to the stored sum:
// Mesa's shader cache keys llvmpipe's code without its vector width, so without a constant
// that differs a 512-bit process could time a ceiling cached at 256 bits, or the reverse
// (PERFORMANCE.md, "512-bit vectors"). One add per invocation, not counted.
override LANES: u32 = 0u;

@group(0) @binding(0) var<storage, read_write> sink: array<vec4<f32>>;

// One operation per step and lane, nothing else in the chain. The division chain alternates
// between x and k/x, the root chains converge to 1: no denormals, no infinities.
fn step(x: vec4<f32>, m: vec4<f32>, k: vec4<f32>) -> vec4<f32> {
    if (OP == 1u) {
        return k / x;
    }
    if (OP == 2u) {
        return sqrt(x);
    }
    if (OP == 3u) {
        return inverseSqrt(x);
    }
    return fma(x, m, k);
}

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let seed = f32(gid.x) * 1e-6 + 0.5;
    var a = vec4<f32>(seed, seed + 1.0, seed + 2.0, seed + 3.0);
    var b = a + vec4<f32>(0.5);
    var c = a + vec4<f32>(0.25);
    var d = a + vec4<f32>(0.75);
    let m = vec4<f32>(0.9999);
    let k = vec4<f32>(1e-4);
    for (var i = 0u; i < ITERATIONS; i++) {
        a = step(a, m, k);
        b = step(b, m, k);
        c = step(c, m, k);
        d = step(d, m, k);
    }
    // Stored so that nothing is optimised away.
    sink[gid.x] = a + b + c + d + vec4<f32>(f32(LANES));
}
