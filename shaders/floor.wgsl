// The memory floor of `deltaspace bench` (NULL_KINEMATICS): a stand-in for `evaluate`.
#import kinematics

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
