// The f32 twin of src/kinematics.rs: the evaluation contract of DESIGN §3.
// Keep in sync with src/kinematics.rs (same branch, same cancellation-free root, same flags)
// and with RobotParams in src/gpu/params.rs (same field order, sizes and offsets).

struct Robot {
    // xyz: uᵢ, the radial unit vectors; w unused (no vec3 in buffers).
    radial: array<vec4<f32>, 3>,
    // xyz: wᵢ, the unit rail directions.
    rail: array<vec4<f32>, 3>,
    // xyz: unit rod directions at home (mid-stroke); ball-joint angles are measured from these.
    home_dir: array<vec4<f32>, 3>,
    // R_b − r_e, mm.
    pivot_offset: f32,
    rod_length: f32,
    stroke_min: f32,
    stroke_max: f32,
    // Ball-joint cone limit in degrees; negative when the robot has none.
    cone_limit_deg: f32,
    // cos(cone_limit_deg), or −2 when there is no cone: the kernel compares cosines, not angles.
    cone_cos: f32,
    _pad0: f32,
    _pad1: f32,
}

// Reason bits, 4 per leg: bit 4·leg + k (src/kinematics.rs REASON_*).
const REASON_NO_SOLUTION: u32 = 0u;
const REASON_BELOW_STROKE: u32 = 1u;
const REASON_ABOVE_STROKE: u32 = 2u;
const REASON_BALL_JOINT: u32 = 3u;
const REASON_ASSEMBLY_MODE_BIT: u32 = 4096u;
// Every leg's ball-joint bit: 0x888.
const BALL_JOINT_BITS: u32 = 2184u;

// Jacobi sweeps for the 3×3 singular values. Convergence is quadratic: 3 sweeps reach f32
// resolution (|Δlci| ≤ 1.2e-6 against the f64 reference over the tests' random geometries),
// 2 do not (3e-3); the f64 reference iterates to convergence, usually in 3–4.
const SVD_SWEEPS: u32 = 3u;

struct Sample {
    q: vec3<f32>,
    reasons: u32,
    lci: f32,
    sigma_max: f32,
    sigma_min: f32,
    t1: f32,
    t2: f32,
    ball_joint_deg: f32,
}

fn reason_bit(leg: u32, kind: u32) -> u32 {
    return 1u << (4u * leg + kind);
}

// The seed's branch s = b − √D, in the form without cancellation when b > 0.
// Returns (q, D); D < 0 means no real solution.
fn leg_root(robot: Robot, leg: u32, p: vec3<f32>) -> vec2<f32> {
    let d = p - robot.pivot_offset * robot.radial[leg].xyz;
    let b = dot(d, robot.rail[leg].xyz);
    let c = dot(d, d) - robot.rod_length * robot.rod_length;
    let disc = b * b - c;
    if (disc < 0.0) {
        return vec2<f32>(0.0, disc);
    }
    let root = sqrt(disc);
    var q: f32;
    if (b > 0.0) {
        q = c / (b + root);
    } else {
        q = b - root;
    }
    return vec2<f32>(q, disc);
}

fn sphere_centre(robot: Robot, leg: u32, q: f32) -> vec3<f32> {
    return robot.pivot_offset * robot.radial[leg].xyz + q * robot.rail[leg].xyz;
}

// Angle between two vectors in degrees, atan2 form (exact near 0°, unlike acos).
fn angle_deg(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return degrees(atan2(length(cross(a, b)), dot(a, b)));
}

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

// Every leg's (q, D) at p.
fn leg_roots(robot: Robot, p: vec3<f32>) -> array<vec2<f32>, 3> {
    return array<vec2<f32>, 3>(leg_root(robot, 0u, p), leg_root(robot, 1u, p), leg_root(robot, 2u, p));
}

// `full` = false skips what only per-sample exports need (the ball-joint angle itself; the
// cone test uses cosines either way). Callers pass a constant, so the dead branch compiles out.
fn evaluate(robot: Robot, p: vec3<f32>, full: bool) -> Sample {
    return evaluate_roots(robot, p, leg_roots(robot, p), full);
}

// `evaluate` from the legs' roots, for a kernel that has already computed them.
fn evaluate_roots(robot: Robot, p: vec3<f32>, roots: array<vec2<f32>, 3>, full: bool) -> Sample {
    let prepared = prepare_roots(robot, p, roots, full);
    if (prepared.sample.reasons != 0u) {
        return prepared.sample;
    }
    let r = prepared.rows;
    return with_singular_values(prepared.sample, sigma_extremes(r[0], r[1], r[2]));
}

// `evaluate` of two positions, their singular values computed side by side
// (sigma_extremes_pair): each result is bit for bit evaluate's.
fn evaluate_pair(robot: Robot, p0: vec3<f32>, p1: vec3<f32>, full: bool) -> array<Sample, 2> {
    let e0 = prepare_roots(robot, p0, leg_roots(robot, p0), full);
    let e1 = prepare_roots(robot, p1, leg_roots(robot, p1), full);
    let sigma = sigma_extremes_pair(e0.rows, e1.rows);
    var out = array<Sample, 2>(e0.sample, e1.sample);
    if (e0.sample.reasons == 0u) {
        out[0] = with_singular_values(e0.sample, sigma.xy);
    }
    if (e1.sample.reasons == 0u) {
        out[1] = with_singular_values(e1.sample, sigma.zw);
    }
    return out;
}

// A sample up to its singular values, and the rows of its Jacobian (the identity when the
// sample is unreachable, so that an SVD run on them anyway stays finite).
struct Prepared {
    sample: Sample,
    rows: array<vec3<f32>, 3>,
}

fn with_singular_values(sample: Sample, sigma: vec2<f32>) -> Sample {
    var s = sample;
    s.sigma_max = sigma.x;
    s.sigma_min = sigma.y;
    s.lci = select(0.0, sigma.y / sigma.x, sigma.x > 0.0);
    return s;
}

// Everything of `evaluate` but the singular values: q, the reasons, t1, t2 and (when
// `full`) the ball-joint angle, with the rows of J for a reachable sample.
fn prepare_roots(robot: Robot, p: vec3<f32>, roots: array<vec2<f32>, 3>, full: bool) -> Prepared {
    var out: Prepared;
    out.rows = array<vec3<f32>, 3>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
    var s: Sample;
    s.q = vec3<f32>(0.0);
    s.reasons = 0u;
    s.lci = 0.0;
    s.sigma_max = 0.0;
    s.sigma_min = 0.0;
    s.t1 = 0.0;
    s.t2 = 0.0;
    s.ball_joint_deg = 0.0;
    // Unit rods: |ρ| = L on every solved leg, so ρ/L needs no square root.
    var units: array<vec3<f32>, 3>;
    let inv_rod = 1.0 / robot.rod_length;
    var min_cos = 2.0;
    var worst_leg = 0u;
    for (var leg = 0u; leg < 3u; leg++) {
        let root = roots[leg];
        if (root.y < 0.0) {
            s.reasons |= reason_bit(leg, REASON_NO_SOLUTION);
            units[leg] = vec3<f32>(0.0, 0.0, 1.0);
            continue;
        }
        let q = root.x;
        s.q[leg] = q;
        if (q < robot.stroke_min) {
            s.reasons |= reason_bit(leg, REASON_BELOW_STROKE);
        }
        if (q > robot.stroke_max) {
            s.reasons |= reason_bit(leg, REASON_ABOVE_STROKE);
        }
        let unit = (p - sphere_centre(robot, leg, q)) * inv_rod;
        let cos_home = dot(unit, robot.home_dir[leg].xyz);
        if (cos_home < robot.cone_cos) {
            s.reasons |= reason_bit(leg, REASON_BALL_JOINT);
        }
        if (cos_home < min_cos) {
            min_cos = cos_home;
            worst_leg = leg;
        }
        units[leg] = unit;
    }
    if (s.reasons != 0u) {
        out.sample = s;
        return out;
    }
    // FK takes the root on the side of n = (c₂−c₁)×(c₃−c₁) with positive z, and
    // det[ρ₁ρ₂ρ₃] = (P − c₁)·n says which side this configuration is on.
    let c0 = sphere_centre(robot, 0u, s.q.x);
    let c1 = sphere_centre(robot, 1u, s.q.y);
    let c2 = sphere_centre(robot, 2u, s.q.z);
    let normal_z = cross(c1 - c0, c2 - c0).z;
    let det = dot(units[0], cross(units[1], units[2]));
    let same_mode = select(det <= 0.0, det >= 0.0, normal_z >= 0.0);
    if (!same_mode) {
        s.reasons |= REASON_ASSEMBLY_MODE_BIT;
        out.sample = s;
        return out;
    }
    // Rows of J: ρᵢ/(ρᵢ·wᵢ) = ρ̂ᵢ/(ρ̂ᵢ·wᵢ).
    var t1 = 1e30;
    for (var leg = 0u; leg < 3u; leg++) {
        let along = dot(units[leg], robot.rail[leg].xyz);
        out.rows[leg] = units[leg] / along;
        t1 = min(t1, abs(along));
    }
    s.t1 = t1;
    s.t2 = abs(det);
    if (full) {
        s.ball_joint_deg = angle_deg(units[worst_leg], robot.home_dir[worst_leg].xyz);
    }
    out.sample = s;
    return out;
}

// Forward kinematics status codes (src/kinematics.rs FkError; FK_BALL_JOINT: the pose exceeds
// the ball-joint cone, which IK refuses).
const FK_OK: u32 = 0u;
const FK_NO_INTERSECTION: u32 = 1u;
const FK_DEGENERATE: u32 = 2u;
const FK_OTHER_BRANCH: u32 = 3u;
const FK_BALL_JOINT: u32 = 4u;

struct Forward {
    p: vec3<f32>,
    status: u32,
    // |det[ρ̂₁ ρ̂₂ ρ̂₃]| of the pose (0 unless status is FK_OK).
    t2: f32,
}

// The f32 twin of `fk` in src/kinematics.rs: the three rod spheres intersected by
// trilateration for any azimuths, the root with the larger z, then IK's branch (ρᵢ·wᵢ ≥ 0)
// and the ball-joint cone checked. The joint values are assumed inside the stroke.
fn forward(robot: Robot, q: vec3<f32>) -> Forward {
    var out: Forward;
    out.p = vec3<f32>(0.0);
    out.status = FK_OK;
    out.t2 = 0.0;
    let c0 = sphere_centre(robot, 0u, q.x);
    let c1 = sphere_centre(robot, 1u, q.y);
    let c2 = sphere_centre(robot, 2u, q.z);
    // f32 resolves lengths to about 1e-7 of the scale; closer than 1e-6 is degenerate.
    let scale = robot.rod_length + abs(robot.pivot_offset) + abs(q.x) + abs(q.y) + abs(q.z);
    let e21 = c1 - c0;
    let d = length(e21);
    let e31 = c2 - c0;
    let ex = e21 / d;
    let i = dot(ex, e31);
    let ey_raw = e31 - i * ex;
    let j = length(ey_raw);
    if (d <= 1e-6 * scale || j <= 1e-6 * scale) {
        out.status = FK_DEGENERATE;
        return out;
    }
    let ey = ey_raw / j;
    let ez = cross(ex, ey);
    let x = 0.5 * d;
    let y = (i * i + j * j) / (2.0 * j) - (i / j) * x;
    let height_squared = robot.rod_length * robot.rod_length - x * x - y * y;
    if (height_squared < 0.0) {
        out.status = FK_NO_INTERSECTION;
        return out;
    }
    let up = select(-ez, ez, ez.z >= 0.0);
    let p = c0 + x * ex + y * ey + sqrt(height_squared) * up;
    out.p = p;
    let inv_rod = 1.0 / robot.rod_length;
    let u0 = (p - c0) * inv_rod;
    let u1 = (p - c1) * inv_rod;
    let u2 = (p - c2) * inv_rod;
    if (dot(u0, robot.rail[0].xyz) < 0.0 || dot(u1, robot.rail[1].xyz) < 0.0
        || dot(u2, robot.rail[2].xyz) < 0.0) {
        out.status = FK_OTHER_BRANCH;
        return out;
    }
    if (dot(u0, robot.home_dir[0].xyz) < robot.cone_cos || dot(u1, robot.home_dir[1].xyz) < robot.cone_cos
        || dot(u2, robot.home_dir[2].xyz) < robot.cone_cos) {
        out.status = FK_BALL_JOINT;
        return out;
    }
    out.t2 = abs(dot(u0, cross(u1, u2)));
    return out;
}

// The memory floor's stand-in for `evaluate` (`deltaspace bench`, NULL_KINEMATICS): cheap, position-dependent (so nothing folds away),
// with a mix of reachable and unreachable samples like a real map.
fn floor_sample(p: vec3<f32>) -> Sample {
    var s: Sample;
    let h = fract(dot(p, vec3<f32>(0.0131, 0.0173, 0.0191)));
    s.q = p;
    s.reasons = select(0u, 1u, h > 0.2);
    s.lci = h;
    s.sigma_max = 1.0 + h;
    s.sigma_min = h;
    s.t1 = h;
    s.t2 = 1.0 - h;
    s.ball_joint_deg = 10.0 * h;
    return s;
}

// Per-layer reductions shared by the two map kernels (workspace.wgsl, sweep.wgsl). Keep in
// sync with LayerAccum in src/gpu/params.rs.
struct LayerAccum {
    reachable: atomic<u32>,
    // max of !bits(r²) over unreachable samples: 0 = none, else r² = bits⁻¹(!value).
    min_unreachable_r2_inv: atomic<u32>,
    lci_lo: atomic<u32>,
    lci_hi: atomic<u32>,
    near_type1: atomic<u32>,
    near_type2: atomic<u32>,
    ball_joint_limited: atomic<u32>,
    assembly_mode: atomic<u32>,
    // Samples that ran any kinematics (the summary kernel skips whole tiles; `deltaspace bench`
    // counts flops from it). The map kernel evaluates every sample and leaves it 0.
    evaluated: atomic<u32>,
}

// One workgroup's sums of the same quantities, flushed to a LayerAccum by its first invocation.
var<workgroup> wg_reachable: atomic<u32>;
var<workgroup> wg_r2_inv: atomic<u32>;
var<workgroup> wg_lci: atomic<u32>;
// Carries out of wg_lci, for a kernel whose workgroup sum may pass 2^32 (sweep.wgsl).
var<workgroup> wg_lci_hi: atomic<u32>;
var<workgroup> wg_near1: atomic<u32>;
var<workgroup> wg_near2: atomic<u32>;
var<workgroup> wg_ball: atomic<u32>;
var<workgroup> wg_mode: atomic<u32>;

// Zeroes the workgroup sums; call from one invocation, then workgroupBarrier().
fn reset_workgroup_sums() {
    atomicStore(&wg_reachable, 0u);
    atomicStore(&wg_r2_inv, 0u);
    atomicStore(&wg_lci, 0u);
    atomicStore(&wg_lci_hi, 0u);
    atomicStore(&wg_near1, 0u);
    atomicStore(&wg_near2, 0u);
    atomicStore(&wg_ball, 0u);
    atomicStore(&wg_mode, 0u);
}

// One lane's sums over its samples, as in LayerAccum (r2_inv: max of !bits(r²)); a lane's lci
// sum must stay below 2^32 (fewer than 4096 samples of 2^20).
struct Sums {
    reachable: u32,
    lci: u32,
    near1: u32,
    near2: u32,
    r2_inv: u32,
    ball: u32,
    mode: u32,
}

// lci in fixed point (2^20 per unit): integer sums are exact and order-independent, so the
// GCI is deterministic.
const LCI_SCALE: f32 = 1048576.0;

fn add_sample(sums: ptr<function, Sums>, s: Sample, p: vec3<f32>, near_type1: f32, near_type2: f32) {
    if (s.reasons == 0u) {
        (*sums).reachable += 1u;
        (*sums).lci += u32(round(s.lci * LCI_SCALE));
        (*sums).near1 += select(0u, 1u, s.t1 < near_type1);
        (*sums).near2 += select(0u, 1u, s.t2 < near_type2);
    } else {
        (*sums).r2_inv = max((*sums).r2_inv, ~bitcast<u32>(dot(p.xy, p.xy)));
        (*sums).ball += select(0u, 1u, (s.reasons & BALL_JOINT_BITS) != 0u);
        (*sums).mode += select(0u, 1u, (s.reasons & REASON_ASSEMBLY_MODE_BIT) != 0u);
    }
}

// Adds a lane's sums to the workgroup's (the lci sum carrying into wg_lci_hi); the caller
// then runs workgroupBarrier() before one invocation flushes them to the layer.
fn add_to_workgroup(sums: Sums) {
    if (sums.reachable != 0u) {
        atomicAdd(&wg_reachable, sums.reachable);
        let old = atomicAdd(&wg_lci, sums.lci);
        if (old + sums.lci < old) {
            atomicAdd(&wg_lci_hi, 1u);
        }
        atomicAdd(&wg_near1, sums.near1);
        atomicAdd(&wg_near2, sums.near2);
    }
    if (sums.r2_inv != 0u) {
        atomicMax(&wg_r2_inv, sums.r2_inv);
        atomicAdd(&wg_ball, sums.ball);
        atomicAdd(&wg_mode, sums.mode);
    }
}
