// The 3×3 singular values by one-sided (Hestenes) Jacobi rotations on the rows: the f32 twin
// of crates/model/src/linalg.rs, branch-free with a fixed number of sweeps.

// Jacobi sweeps for the 3×3 singular values. Convergence is quadratic: 3 sweeps reach f32
// resolution (|Δlci| ≤ 1.2e-6 against the f64 reference over the tests' random geometries),
// 2 do not (3e-3); the f64 reference iterates to convergence, usually in 3–4.
const SVD_SWEEPS: u32 = 3u;

// One one-sided Jacobi rotation making a and b orthogonal (src/linalg.rs), branch-free so
// that SIMD lanes never diverge: an already orthogonal pair gets the identity. The rotation is
// linalg.rs's, written without its divisions: with d = β − α and g = 2γ, linalg.rs's
// t = sign(ζ)/(|ζ| + √(1 + ζ²)) for ζ = d/g is sign(d)·g/h with h = |d| + √(d² + g²), so
// c = 1/√(1 + t²) = h/√(h² + g²) and s = c·t = sign(d)·g/√(h² + g²). One square root and one
// inverse square root in the chain instead of two divisions, a square root and an inverse
// square root: 15 % more samples/s (PERFORMANCE.md, item 21). sign(0) is +1 as in Rust's
// signum (WGSL's sign(0) is 0, which would skip the 45° rotation that equal norms need,
// e.g. mirror-symmetric legs at x = 0).
fn jacobi_pair(a: ptr<function, vec3<f32>>, b: ptr<function, vec3<f32>>) {
    let va = *a;
    let vb = *b;
    let alpha = dot(va, va);
    let beta = dot(vb, vb);
    let gamma = dot(va, vb);
    let d = beta - alpha;
    let g = 2.0 * gamma;
    let h = abs(d) + sqrt(d * d + g * g);
    let w = inverseSqrt(h * h + g * g);
    // Orthogonal to f32 resolution (|γ| ≤ ε·√(αβ), compared in squares), or columns so long
    // that d² would overflow (rows of J near a type-1 singularity, |ρ̂·w| < 1e-9): no rotation.
    let skip = gamma * gamma <= 1.4210855e-14 * (alpha * beta) || !(h <= 1e18);
    let c = select(h * w, 1.0, skip);
    let s = select(select(-g, g, d >= 0.0) * w, 0.0, skip);
    *a = c * va - s * vb;
    *b = s * va + c * vb;
}

// (σmax, σmin) of the matrix with rows r0, r1, r2.
fn sigma_extremes(r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>) -> vec2<f32> {
    var a = r0;
    var b = r1;
    var c = r2;
    for (var sweep = 0u; sweep < SVD_SWEEPS; sweep++) {
        jacobi_pair(&a, &b);
        jacobi_pair(&a, &c);
        jacobi_pair(&b, &c);
    }
    let la = length(a);
    let lb = length(b);
    let lc = length(c);
    return vec2<f32>(max(la, max(lb, lc)), min(la, min(lb, lc)));
}

// sigma_extremes of two matrices at once, rotation by rotation: each matrix gets exactly the
// arithmetic of sigma_extremes, and the two independent chains let a CPU's out-of-order core
// overlap them (PERFORMANCE.md, item 22). (σmax, σmin) of m0 in xy, of m1 in zw.
fn sigma_extremes_pair(m0: array<vec3<f32>, 3>, m1: array<vec3<f32>, 3>) -> vec4<f32> {
    var a0 = m0[0];
    var b0 = m0[1];
    var c0 = m0[2];
    var a1 = m1[0];
    var b1 = m1[1];
    var c1 = m1[2];
    for (var sweep = 0u; sweep < SVD_SWEEPS; sweep++) {
        jacobi_pair(&a0, &b0);
        jacobi_pair(&a1, &b1);
        jacobi_pair(&a0, &c0);
        jacobi_pair(&a1, &c1);
        jacobi_pair(&b0, &c0);
        jacobi_pair(&b1, &c1);
    }
    let l0 = vec3<f32>(length(a0), length(b0), length(c0));
    let l1 = vec3<f32>(length(a1), length(b1), length(c1));
    return vec4<f32>(
        max(l0.x, max(l0.y, l0.z)),
        min(l0.x, min(l0.y, l0.z)),
        max(l1.x, max(l1.y, l1.z)),
        min(l1.x, min(l1.y, l1.z)),
    );
}
