// A sample's evaluation from its architecture's parts, written once for every architecture:
// the kinematics part (imported as `kinematics`) defines `Robot`, `Roots`, `leg_roots` and
// `prepare_roots`, and imports this part; the singular values come from svd.wgsl.
#import svd

// `full` = false skips what only per-sample exports need (the reach margin, the ball-joint
// angle itself; the cone test uses cosines either way). Callers pass a constant, so the dead
// branch compiles out.
fn evaluate(robot: Robot, p: vec3<f32>, full: bool) -> Sample {
    return evaluate_roots(robot, p, leg_roots(robot, p), full);
}

// `evaluate` from the legs' roots, for a kernel that has already computed them.
fn evaluate_roots(robot: Robot, p: vec3<f32>, roots: Roots, full: bool) -> Sample {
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

// A sample up to its singular values, and the rows of its Jacobian (in the units its σ are
// exported in; the identity when the sample is unreachable, so that an SVD run on them
// anyway stays finite).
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
