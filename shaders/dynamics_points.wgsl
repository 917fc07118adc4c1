// The dynamics at rest of a list of points: each point's sample (kinematics) and, where it
// is reachable, its dynamics (NaN where not). Today only tests/gpu_dynamics.rs runs it,
// away from singularities (t1, t2 >= 0.1): near them the divisions by det and by rho.w give
// large or non-finite values, which the maps (DESIGN §8, next) must flag as the CPU does.
#import kinematics
#import dynamics

@group(0) @binding(0) var<uniform> robot: Robot;
@group(0) @binding(1) var<uniform> dyn_params: DynamicsParams;
@group(0) @binding(2) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> out: array<DynamicsSample>;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let index = id.x;
    if (index >= arrayLength(&points)) {
        return;
    }
    let p = points[index].xyz;
    let s = evaluate(robot, p, false);
    if (s.reasons == 0u) {
        out[index] = dynamics_at_rest(robot, dyn_params, p, s.q);
    } else {
        out[index] = dynamics_none();
    }
}
