//! Trajectory planning, part 3: how a plan is sampled. A step must hold ten samples in
//! every ramp (RAMP_SAMPLES), or the ramps' speed and acceleration peaks go unseen.
//! (Limits, blends, workspace checks and bad input: tests/trajectory_checks.rs.)

mod traj_common;
use traj_common::*;

/// A move so fast that its ramps last 0.22 ms: the default 1 ms step would sample it at rest
/// twice and report no violation, so a step over a tenth of a ramp is refused, naming --dt
/// and the largest step accepted; at that step the joint-speed violation is seen.
#[test]
fn a_step_coarser_than_a_tenth_of_the_shortest_ramp_is_refused() {
    let model = igus();
    let fast = "points = [[0, 0, 400], [50, 0, 400]]\nmode = \"linear\"\nplanner = \"trapezoid\"\n\
                v_max = [1e9, 1e9, 1e9]\na_max = [1e9, 1e9, 1e9]\n";
    let plan = planned(&model, fast, Overrides::default());
    let ramp = plan.segments[0].profile.t_accel;
    assert!((ramp - 2.236e-4).abs() < 1e-6, "{ramp}");
    let err = sample_plan(&model, &plan, 1e-3).unwrap_err();
    let message = err.to_string();
    for part in ["--dt = 0.001", "segment 1's", "2.236e-4 s", "2.236e-5] s"] {
        assert!(message.contains(part), "{message}");
    }
    assert!(sample_plan(&model, &plan, ramp / 9.0).is_err());
    let samples = sample_plan(&model, &plan, 2.236e-5).unwrap();
    let limits = DriveLimits {
        joint_v_max: Some([10.0; 3]),
        ..DriveLimits::default()
    };
    assert!(!validate(&plan, &samples, &limits).is_clean());
    // With a 200 s dwell after it, no step both sees the ramps and keeps to MAX_SAMPLES.
    let long = format!("{fast}dwell = 200\n");
    let plan = planned(&model, &long, Overrides::default());
    let err = sample_plan(&model, &plan, 1e-3).unwrap_err();
    assert!(
        matches!(err, TrajectoryError::RampTooShort { segment: 1, .. }),
        "{err}"
    );
    assert!(
        err.to_string().contains("lower v_max or raise a_max"),
        "{err}"
    );
}
