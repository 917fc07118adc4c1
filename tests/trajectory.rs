//! Trajectory planning: the seed's example against its own formulas worked by hand, the
//! corrected planners' limits on every sample, blends, workspace checks, and bad input.

use deltaspace::kinematics::{evaluate, fk, leg_root, rod_vector, Model};
use deltaspace::trajectory::profile::{time_optimal, AxisLimits};
use deltaspace::trajectory::sample::OutReason;
use deltaspace::trajectory::*;
use deltaspace::Geometry;
use glam::DVec3;
use rand::{Rng, SeedableRng};

const SEED_PICK: &str = include_str!("../examples/seed-pick.toml");

fn igus() -> Model {
    Model::new(&Geometry::igus_delta_360()).expect("the preset is valid")
}

fn parse(text: &str, overrides: Overrides) -> Waypoints {
    Waypoints::parse(text, "test.toml", overrides).expect("valid waypoint file")
}

fn planned(model: &Model, text: &str, overrides: Overrides) -> Plan {
    plan(model, &parse(text, overrides)).expect("plannable")
}

fn close(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: {actual} vs {expected} (difference {:e})",
        actual - expected
    );
}

fn two_points(planner: &str, mode: &str, a: DVec3, b: DVec3, limits: &str) -> String {
    format!(
        "planner = \"{planner}\"\nmode = \"{mode}\"\n{limits}\npoints = [[{}, {}, {}], [{}, {}, {}]]\n",
        a.x, a.y, a.z, b.x, b.y, b.z
    )
}

fn linear_override() -> Overrides {
    Overrides {
        mode: Some(Mode::Linear),
        planner: None,
    }
}

/// moveL of the seed's example, worked by hand with its trajectory_gen (v = (3, 7, 3),
/// a = (1, 1, 1); for d < 0 it negates v and a, so each quotient is positive):
///
/// Segment 1, d = (−40, −90, 405) − (−60, 40, 405) = (20, −130, 0):
///   x: |20| ≥ 3²/1 → Ta = 3/1 = 3, T = (20·1 + 9)/(1·3) = 29/3
///   y: v = −7, a = −1; |−130| ≥ 49 → Ta = −7/−1 = 7, T = (−130·−1 + 49)/(−1·−7) = 179/7
///   z: |0| ≥ 9 is false → Ta = √(0/1) = 0, T = 2·0 = 0 (no NaN for one still axis)
///   Ta = max = 7, T = max = 179/7, T − Ta = 130/7
///   v = d/(T − Ta) = (14/13, −7, 0) mm/s, a = d/(Ta(T − Ta)) = d/130 = (2/13, −1, 0) mm/s²
/// Segment 2, d = (0, 0, 25): z: 25 ≥ 9 → Ta = 3, T = (25 + 9)/3 = 34/3; x, y: 0, 0
///   v = 25/(34/3 − 3) = 3 mm/s, a = 25/(3·25/3) = 1 mm/s²
/// Chaining: end_time = T + 0.01, and the second moveL starts there (+1e-5 dropped).
#[test]
fn seed_example_linear_matches_its_formulas_by_hand() {
    let model = igus();
    let plan = planned(&model, SEED_PICK, linear_override());
    assert_eq!(plan.planner, Planner::Seed);
    let [first, second] = &plan.segments[..] else {
        panic!("two segments")
    };
    let tol = 1e-9;
    let seed = first.seed.expect("seed breakdown");
    for (axis, (ta, t)) in [(3.0, 29.0 / 3.0), (7.0, 179.0 / 7.0), (0.0, 0.0)]
        .iter()
        .enumerate()
    {
        close(seed.axes[axis].t_accel, *ta, tol, "segment 1 Ta(i)");
        close(seed.axes[axis].t_total, *t, tol, "segment 1 T(i)");
    }
    close(first.profile.t_accel, 7.0, tol, "segment 1 t_accel");
    close(first.profile.t_total, 179.0 / 7.0, tol, "segment 1 t_total");
    for (axis, (v, a)) in [(14.0 / 13.0, 2.0 / 13.0), (-7.0, -1.0), (0.0, 0.0)]
        .iter()
        .enumerate()
    {
        close(seed.v_cruise[axis], *v, tol, "segment 1 v_cruise");
        close(first.v_cruise()[axis], *v, tol, "segment 1 profile cruise");
        close(seed.a_accel[axis], *a, tol, "segment 1 a");
    }
    let seed = second.seed.expect("seed breakdown");
    close(second.profile.t_accel, 3.0, tol, "segment 2 t_accel");
    close(second.profile.t_total, 34.0 / 3.0, tol, "segment 2 t_total");
    for (axis, v) in [0.0, 0.0, 3.0].iter().enumerate() {
        close(seed.v_cruise[axis], *v, tol, "segment 2 v_cruise");
    }
    close(seed.a_accel[2], 1.0, tol, "segment 2 a");
    close(second.t_start, 179.0 / 7.0 + 0.01, tol, "segment 2 start");
    close(
        plan.duration,
        179.0 / 7.0 + 34.0 / 3.0 + 0.02,
        tol,
        "duration",
    );
    // Mid-cruise the commanded velocity is the cruise velocity, and the move lands exactly.
    let cruise = plan.state_at(12.0);
    close(cruise.velocity[0], 14.0 / 13.0, tol, "vx at t = 12 s");
    close(cruise.velocity[1], -7.0, tol, "vy at t = 12 s");
    let end = plan.state_at(plan.duration);
    close(end.position[2], 430.0, 1e-9, "final z");
}

/// moveJ of the same example. Joint values from the seed's own backwards_kinematics
/// (evaluated separately, its lines verbatim, with const_r_b 222.247, const_r_m 42, const_l 400):
const SEED_Q: [[f64; 3]; 3] = [
    [37.190384579708564, 79.6116269729481, 40.703217510142736],
    [91.05121756894926, 56.1238730421274, 25.380651393809103],
    [113.52197984768219, 82.74940494534678, 55.20683560270544],
];

/// Segment 1, Δq = (53.86…, −23.49…, −15.32…):
///   q1: 53.86 ≥ 9 → Ta = 3, T = Δ/3 + 3 = 20.95
///   q2: |Δ| = 23.49 < 49 → Ta = √(Δ/a) = √23.49 = 4.846 (a negated too), T = 2·Ta
///   q3: |Δ| = 15.32 ≥ 9 → Ta = 3, T = |Δ|/3 + 3
///   Ta = √|Δq2| (from q2), T = |Δq1|/3 + 3 (from q1): the two maxima come from different
///   axes, so q1 must cover its distance in T − Ta < T1 − Ta1: v1 = 3.344 > v_max = 3.
/// Segment 2, Δq = (22.47…, 26.63…, 29.83…): Ta = √Δq2 (q2 is short: 26.6 < 49),
///   T = Δq3/3 + 3 (q3): v3 = 3.83 > 3. The second moveJ starts at T1 + 0.01 + 0.01.
#[test]
fn seed_example_joint_matches_its_formulas_by_hand() {
    let model = igus();
    let overrides = Overrides {
        mode: Some(Mode::Joint),
        planner: None,
    };
    let plan = planned(&model, SEED_PICK, overrides);
    let tol = 1e-9;
    for (segment, q) in plan.segments.iter().zip(SEED_Q.windows(2)) {
        let ends = [segment.from_q.unwrap(), segment.to_q.unwrap()];
        for (ours, seeds) in ends.iter().flatten().zip(q.iter().flatten()) {
            close(*ours, *seeds, tol, "IK = the seed's IK");
        }
    }
    let delta = |k: usize| -> [f64; 3] { std::array::from_fn(|i| SEED_Q[k + 1][i] - SEED_Q[k][i]) };
    let d1 = delta(0);
    let (ta1, t1) = (d1[1].abs().sqrt(), d1[0].abs() / 3.0 + 3.0);
    let d2 = delta(1);
    let (ta2, t2) = (d2[1].sqrt(), d2[2] / 3.0 + 3.0);
    for (segment, d, ta, t) in [
        (&plan.segments[0], d1, ta1, t1),
        (&plan.segments[1], d2, ta2, t2),
    ] {
        let seed = segment.seed.expect("seed breakdown");
        close(segment.profile.t_accel, ta, tol, "t_accel");
        close(segment.profile.t_total, t, tol, "t_total");
        for (axis, d) in d.iter().enumerate() {
            close(seed.v_cruise[axis], d / (t - ta), tol, "v_cruise");
            close(seed.a_accel[axis], d / (ta * (t - ta)), tol, "a");
        }
    }
    close(
        plan.segments[0].seed.unwrap().axes[0].t_total,
        t1,
        tol,
        "q1 sets T",
    );
    close(
        plan.segments[0].seed.unwrap().axes[1].t_total,
        2.0 * ta1,
        tol,
        "q2 is short",
    );
    close(
        plan.segments[1].t_start,
        t1 + 0.02,
        tol,
        "second moveJ start",
    );
    close(plan.duration, t1 + t2 + 0.03, tol, "duration");

    // Validation catches the seed breaking its own limit: q1 passes 3 mm/s during the ramp.
    let dt = 1e-3;
    let samples = sample_plan(&model, &plan, dt).unwrap();
    let validation = validate(&plan, &samples, &DriveLimits::default());
    let first = validation.first.expect("the seed exceeds v_max");
    assert_eq!(first.kind, ViolationKind::SegmentSpeed);
    assert_eq!((first.segment, first.leg), (1, Some(1)));
    let crossing = 3.0 / plan.segments[0].seed.unwrap().a_accel[0];
    assert!(
        first.t >= crossing && first.t < crossing + dt + 1e-12,
        "{} vs {crossing}",
        first.t
    );
}

#[test]
fn trapezoid_equals_the_seed_where_the_seed_keeps_its_limits_and_fixes_it_elsewhere() {
    let model = igus();
    for mode in [Mode::Linear, Mode::Joint] {
        let seed = planned(
            &model,
            SEED_PICK,
            Overrides {
                mode: Some(mode),
                planner: None,
            },
        );
        let fixed = planned(
            &model,
            SEED_PICK,
            Overrides {
                mode: Some(mode),
                planner: Some(Planner::Trapezoid),
            },
        );
        let samples = sample_plan(&model, &fixed, 1e-3).unwrap();
        assert!(validate(&fixed, &samples, &DriveLimits::default()).is_clean());
        for (s, f) in seed.segments.iter().zip(&fixed.segments) {
            let keeps = s
                .v_cruise()
                .iter()
                .zip(&s.spec.v_max)
                .all(|(v, m)| v.abs() <= *m);
            if keeps {
                close(f.profile.t_total, s.profile.t_total, 1e-12, "same T");
                close(f.profile.t_accel, s.profile.t_accel, 1e-12, "same Ta");
            } else {
                // The seed's T = max Tᵢ bounds every legal profile from below; the fix keeps
                // it here and changes the accelerate time the seed took from the wrong axis.
                assert!(f.profile.t_total >= s.profile.t_total - 1e-12);
                assert!((f.profile.t_accel - s.profile.t_accel).abs() > 1e-3);
            }
        }
    }
}

#[test]
fn zero_length_segment_is_an_error_under_seed_and_takes_no_time_otherwise() {
    let model = igus();
    let text = |planner: &str| {
        format!(
            "planner = \"{planner}\"\nmode = \"linear\"\nv_max = 5\na_max = 2\nj_max = 10\n\
             points = [[0, 0, 420], [0, 0, 420], [10, 0, 420]]\n"
        )
    };
    let err = plan(&model, &parse(&text("seed"), Overrides::default())).unwrap_err();
    assert_eq!(err, TrajectoryError::SeedZeroLength { segment: 1 });
    assert!(err.to_string().contains("0/0"), "{err}");
    for planner in ["trapezoid", "scurve"] {
        let plan = planned(&model, &text(planner), Overrides::default());
        let still = &plan.segments[0];
        assert_eq!((still.profile.t_total, still.duration), (0.0, 0.0));
        assert_eq!(still.v_cruise(), [0.0; 3]);
        let samples = sample_plan(&model, &plan, 1e-3).unwrap();
        for s in &samples {
            let p = s.p.unwrap();
            assert!(
                p.is_finite()
                    && s.v.unwrap().is_finite()
                    && s.qd.unwrap().iter().all(|x| x.is_finite())
            );
        }
        close(samples.last().unwrap().p.unwrap().x, 10.0, 1e-12, "lands");
    }
}

#[test]
fn single_moving_axis_and_triangular_profiles_by_hand() {
    let model = igus();
    let a = DVec3::new(10.0, -20.0, 410.0);
    // Long move on z: trapezoid with Ta = v/a = 2.5 s, T = d/v + v/a = 6 + 2.5 s.
    let plan = planned(
        &model,
        &two_points(
            "trapezoid",
            "linear",
            a,
            a + DVec3::Z * 30.0,
            "v_max = 5\na_max = 2",
        ),
        Overrides::default(),
    );
    let segment = &plan.segments[0];
    close(segment.profile.t_accel, 2.5, 1e-12, "Ta");
    close(segment.profile.t_total, 8.5, 1e-12, "T");
    assert_eq!(segment.v_cruise(), [0.0, 0.0, 5.0]);
    for s in sample_plan(&model, &plan, 1e-3).unwrap() {
        let p = s.p.unwrap();
        assert_eq!((p.x, p.y), (a.x, a.y), "still axes stay exactly still");
    }
    // Short move: 4 < v²/a = 12.5, a triangle with Ta = √(d/a) = √2, peak v = √(d·a).
    let plan = planned(
        &model,
        &two_points(
            "trapezoid",
            "linear",
            a,
            a - DVec3::Y * 4.0,
            "v_max = 5\na_max = 2",
        ),
        Overrides::default(),
    );
    let segment = &plan.segments[0];
    close(segment.profile.t_accel, 2f64.sqrt(), 1e-12, "triangle Ta");
    close(
        segment.profile.t_total,
        2.0 * 2f64.sqrt(),
        1e-12,
        "triangle T",
    );
    close(
        segment.v_cruise()[1],
        -(8f64.sqrt()),
        1e-12,
        "triangle peak",
    );
    // The seed's short-move branch is the same triangle.
    let seed = planned(
        &model,
        &two_points(
            "seed",
            "linear",
            a,
            a - DVec3::Y * 4.0,
            "v_max = 5\na_max = 2",
        ),
        Overrides::default(),
    );
    close(
        seed.segments[0].profile.t_total,
        2.0 * 2f64.sqrt(),
        1e-12,
        "seed triangle",
    );
}

/// Peak |v|, |a|, |j| per axis over a dense evaluation of the profile, relative to the limits.
fn worst_ratio(profile: &SyncProfile, d: [f64; 3], limits: &AxisLimits) -> [f64; 3] {
    let mut worst = [0.0_f64; 3];
    let steps = 4000;
    for n in 0..=steps {
        let state = profile.eval(profile.t_total * n as f64 / steps as f64);
        for axis in 0..3 {
            worst[0] = worst[0].max((d[axis] * state.velocity).abs() / limits.v_max[axis]);
            worst[1] = worst[1].max((d[axis] * state.acceleration).abs() / limits.a_max[axis]);
            if let Some(j) = limits.j_max {
                worst[2] = worst[2].max((d[axis] * state.jerk).abs() / j[axis]);
            }
        }
    }
    worst
}

#[test]
fn trapezoid_and_scurve_limits_hold_on_every_axis_and_one_is_reached() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for case in 0..300 {
        let d: [f64; 3] = std::array::from_fn(|_| {
            if rng.random_bool(0.2) {
                0.0
            } else {
                rng.random_range(-200.0..200.0)
            }
        });
        let scurve = case % 2 == 1;
        let limits = AxisLimits {
            v_max: std::array::from_fn(|_| rng.random_range(1.0..80.0)),
            a_max: std::array::from_fn(|_| rng.random_range(0.5..400.0)),
            j_max: scurve.then(|| std::array::from_fn(|_| rng.random_range(1.0..5000.0))),
        };
        let profile = time_optimal(d, &limits);
        if d == [0.0; 3] {
            assert_eq!(profile, SyncProfile::STILL);
            continue;
        }
        let state = profile.eval(profile.t_total);
        assert_eq!(state.position, 1.0);
        assert!(
            profile.t_total >= 2.0 * profile.t_accel - 1e-12
                && profile.t_accel >= 2.0 * profile.t_jerk - 1e-12
        );
        let worst = worst_ratio(&profile, d, &limits);
        assert!(
            worst.iter().all(|r| *r <= 1.0 + 1e-9),
            "case {case}: {worst:?}"
        );
        // Time-optimal: some limit binds (a slower, still legal profile would pass above).
        let binding = worst.iter().fold(0.0_f64, |a, b| a.max(*b));
        assert!(
            binding > 0.999,
            "case {case}: nothing binds ({worst:?}), {profile:?}"
        );
        if scurve {
            let trapezoid = time_optimal(
                d,
                &AxisLimits {
                    j_max: None,
                    ..limits
                },
            );
            assert!(profile.t_total >= trapezoid.t_total - 1e-12);
        }
    }
}

/// A four-point pick path with a via that reverses y, blended, for both corrected planners.
fn blend_file(planner: &str, blend: bool) -> String {
    format!(
        "planner = \"{planner}\"\nmode = \"linear\"\nblend = {blend}\nv_max = [40, 40, 20]\n\
         a_max = [200, 200, 100]\nj_max = 2000\n\
         points = [[-80, 40, 400], [0, 60, 420], [60, -40, 420], [80, -60, 440]]\n"
    )
}

#[test]
fn blends_are_velocity_continuous_keep_limits_and_do_not_stop() {
    let model = igus();
    for planner in ["trapezoid", "scurve"] {
        let plan = planned(&model, &blend_file(planner, true), Overrides::default());
        let stopped = planned(&model, &blend_file(planner, false), Overrides::default());
        assert!(plan.segments[..2].iter().all(|s| s.blend_into_next));
        assert!(plan.duration < stopped.duration, "blending saves time");
        let dt = 1e-4;
        let samples = sample_plan(&model, &plan, dt).unwrap();
        let limits = plan.segments[0].spec.clone();
        for pair in samples.windows(2) {
            let (v0, v1) = (pair[0].v.unwrap(), pair[1].v.unwrap());
            for axis in 0..3 {
                // Continuity: no step bigger than the acceleration limit allows in dt.
                let step = (v1[axis] - v0[axis]).abs();
                assert!(
                    step <= limits.a_max[axis] * dt * (1.0 + 1e-6),
                    "{planner}: jump {step} at t = {}",
                    pair[1].t
                );
            }
        }
        for s in &samples {
            for axis in 0..3 {
                assert!(s.axis_v[axis].abs() <= limits.v_max[axis] * (1.0 + 1e-9));
                assert!(
                    s.axis_a[axis].abs() <= limits.a_max[axis] * (1.0 + 1e-9),
                    "{planner} a at {}",
                    s.t
                );
                assert!(s.axis_j[axis].abs() <= 2000.0 * (1.0 + 1e-9));
            }
        }
        // No stop at the vias: the speed stays well above zero between start and end.
        let moving = samples
            .iter()
            .filter(|s| s.t > 0.5 && s.t < plan.duration - 0.5);
        let slowest = moving
            .map(|s| s.v.unwrap().length())
            .fold(f64::INFINITY, f64::min);
        assert!(slowest > 5.0, "{planner}: slowest {slowest} mm/s");
        let end = samples.last().unwrap();
        assert!((end.p.unwrap() - DVec3::new(80.0, -60.0, 440.0)).length() < 1e-9);
        assert!(validate(&plan, &samples, &DriveLimits::default()).is_clean());
    }
}

#[test]
fn linear_move_through_an_unreachable_region_is_caught_at_the_right_time() {
    let model = igus();
    // Both ends have carriage 1 at 3 mm, just inside stroke_min = 0. The q1 = 3 surface is a
    // sphere bulging into the workspace, so the straight chord between them dips above it.
    let a = fk(&model, [3.0, 20.0, 120.0]).unwrap();
    let b = fk(&model, [3.0, 120.0, 20.0]).unwrap();
    assert!(evaluate(&model, a).reachable && evaluate(&model, b).reachable);
    let q1 = |u: f64| leg_root(&model, 0, a.lerp(b, u)).q.unwrap();
    assert!(
        q1(0.5) < 0.0,
        "the middle is above the stroke end: q1 = {}",
        q1(0.5)
    );
    let (mut lo, mut hi) = (0.0, 0.5);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if q1(mid) >= 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let plan = planned(
        &model,
        &two_points("trapezoid", "linear", a, b, "v_max = 20\na_max = 50"),
        Overrides::default(),
    );
    let profile = plan.segments[0].profile;
    let (mut t_lo, mut t_hi) = (0.0, profile.t_total);
    for _ in 0..100 {
        let mid = 0.5 * (t_lo + t_hi);
        if profile.eval(mid).position < hi {
            t_lo = mid
        } else {
            t_hi = mid
        }
    }
    let dt = 1e-3;
    let samples = sample_plan(&model, &plan, dt).unwrap();
    let validation = validate(&plan, &samples, &DriveLimits::default());
    let first = validation.first.expect("the chord leaves the workspace");
    assert_eq!(
        first.kind,
        ViolationKind::Unreachable(OutReason::BelowStroke)
    );
    assert_eq!((first.segment, first.leg), (1, Some(1)));
    assert!(first.value < 0.0);
    // The worst sample is the chord's midpoint, farthest above the q1 = 0 surface.
    let group = &validation.groups[0];
    assert_eq!(group.first, first);
    assert!(
        (group.worst - q1(0.5)).abs() < 1e-3,
        "worst {} vs {}",
        group.worst,
        q1(0.5)
    );
    assert!(
        first.t >= t_hi - 1e-9 && first.t < t_hi + dt,
        "caught at {} s, crossing at {t_hi} s",
        first.t
    );
}

#[test]
fn joint_move_whose_curved_path_leaves_the_workspace_is_caught() {
    // The igus with rails lengthened to 300 mm: far down the rails a rod can swing past
    // perpendicular to its rail, which the preset's 146.8 mm stroke never allows.
    let mut geometry = Geometry::igus_delta_360();
    geometry.stroke_max = 300.0;
    let model = Model::new(&geometry).unwrap();
    let (qa, qb) = ([15.0, 15.0, 130.0], [285.0, 285.0, 285.0]);
    let (a, b) = (fk(&model, qa).unwrap(), fk(&model, qb).unwrap());
    assert!(evaluate(&model, a).reachable && evaluate(&model, b).reachable);
    let limits = "v_max = 50\na_max = 500";
    let dt = 1e-3;
    let check = |mode: &str| {
        let plan = planned(
            &model,
            &two_points("trapezoid", mode, a, b, limits),
            Overrides::default(),
        );
        let samples = sample_plan(&model, &plan, dt).unwrap();
        (validate(&plan, &samples, &DriveLimits::default()), plan)
    };
    let (straight, _) = check("linear");
    assert!(
        straight.is_clean(),
        "the straight line stays inside: {:?}",
        straight.first
    );
    let (curved, plan) = check("joint");
    let first = curved.first.expect("the joint move leaves the workspace");
    assert_eq!(
        first.kind,
        ViolationKind::Unreachable(OutReason::RodPastPerpendicular)
    );
    assert_eq!(first.leg, Some(1));
    // Where rod 1 turns perpendicular along the joint-space line, found independently.
    let along_rail = |u: f64| {
        let q: [f64; 3] = std::array::from_fn(|i| qa[i] + u * (qb[i] - qa[i]));
        let p = deltaspace::kinematics::sphere_intersection(&model, q).unwrap();
        rod_vector(&model, 0, p, q[0]).dot(model.rail[0])
    };
    // Rod 1 is back on the IK side further on (u ≈ 0.85), so bracket the first crossing only.
    let (mut lo, mut hi) = (0.0, 0.825);
    assert!(along_rail(lo) > 0.0 && along_rail(hi) < 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if along_rail(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let profile = plan.segments[0].profile;
    let (mut t_lo, mut t_hi) = (0.0, profile.t_total);
    for _ in 0..100 {
        let mid = 0.5 * (t_lo + t_hi);
        if profile.eval(mid).position < hi {
            t_lo = mid
        } else {
            t_hi = mid
        }
    }
    assert!(
        first.t >= t_hi - 1e-9 && first.t < t_hi + dt,
        "caught at {} s, crossing at {t_hi} s",
        first.t
    );
}

#[test]
fn joint_rates_agree_with_finite_differences_and_joint_moves_curve() {
    let model = igus();
    let dt = 1e-3;
    for mode in [Mode::Linear, Mode::Joint] {
        // The S-curve keeps q̈ continuous, so a central difference is good to O(dt²).
        let text = format!("{SEED_PICK}\nj_max = 5\n");
        let overrides = Overrides {
            mode: Some(mode),
            planner: Some(Planner::SCurve),
        };
        let plan = planned(&model, &text, overrides);
        let samples = sample_plan(&model, &plan, dt).unwrap();
        for window in samples.windows(3) {
            let [before, here, after] = window else {
                continue;
            };
            if before.segment != after.segment {
                continue;
            }
            let (q0, q2, qd) = (before.q.unwrap(), after.q.unwrap(), here.qd.unwrap());
            for leg in 0..3 {
                close(
                    qd[leg],
                    (q2[leg] - q0[leg]) / (2.0 * dt),
                    1e-5,
                    "q̇ vs central difference",
                );
            }
            if let (Some(p0), Some(p2), Some(v)) = (before.p, after.p, here.v) {
                assert!(
                    ((p2 - p0) / (2.0 * dt) - v).length() < 1e-5,
                    "ṗ vs central difference"
                );
            }
        }
        let limits = DriveLimits::default();
        let validation = validate(&plan, &samples, &limits);
        let waypoints = parse(&text, overrides);
        let report = report::build(
            "igus",
            &waypoints,
            &plan,
            &samples,
            &validation,
            &limits,
            dt,
        );
        let fd_error = report.totals.jacobian_fd_max_error;
        match mode {
            Mode::Linear => assert!(fd_error.unwrap() < 1e-5, "{fd_error:?}"),
            Mode::Joint => assert_eq!(fd_error, None, "only linear moves go through the Jacobian"),
        }
        let bulge = report.segments[0].max_chord_deviation;
        match mode {
            Mode::Linear => assert!(bulge < 1e-9, "a linear move is straight: {bulge}"),
            Mode::Joint => assert!(bulge > 1.0, "a joint move curves: {bulge} mm"),
        }
    }
}

/// The field a bad file names, and a fragment of its message.
fn rejected(text: &str) -> TrajectoryError {
    Waypoints::parse(text, "bad.toml", Overrides::default()).expect_err("rejected")
}

const GOOD: &str = "mode = \"linear\"\nv_max = [3, 7, 3]\na_max = [1, 1, 1]\n\
                    points = [[0, 0, 400], [10, 0, 400]]\n";

#[test]
fn bad_input_names_the_field() {
    assert!(Waypoints::parse(GOOD, "good.toml", Overrides::default()).is_ok());
    let cases: Vec<(String, &str)> = vec![
        (GOOD.replace("v_max = [3, 7, 3]\n", ""), "v_max"),
        (GOOD.replace("a_max = [1, 1, 1]\n", ""), "a_max"),
        (GOOD.replace("mode = \"linear\"\n", ""), "mode"),
        (
            "mode = \"linear\"\nv_max = 1\na_max = 1\n".to_string(),
            "points",
        ),
        (GOOD.replace("[3, 7, 3]", "[3, 0, 3]"), "v_max[1]"),
        (GOOD.replace("[3, 7, 3]", "[3, -7, 3]"), "v_max[1]"),
        (GOOD.replace("a_max = [1, 1, 1]", "a_max = -1"), "a_max"),
        (GOOD.replace("a_max = [1, 1, 1]", "a_max = 0"), "a_max"),
        (GOOD.replace("a_max = [1, 1, 1]", "a_max = [1, 1]"), "a_max"),
        (
            GOOD.replace("v_max = [3, 7, 3]", "v_max = \"fast\""),
            "v_max",
        ),
        (GOOD.replace("\"linear\"", "\"lin\""), "mode"),
        (format!("planner = \"bang-bang\"\n{GOOD}"), "planner"),
        (format!("planner = \"scurve\"\n{GOOD}"), "j_max"),
        (format!("dwell = -1\n{GOOD}"), "dwell"),
        (format!("vmax = 3\n{GOOD}"), "vmax"),
        (GOOD.replace("[10, 0, 400]]", "[10, 0]]"), "points[1]"),
        (
            format!(
                "planner = \"seed\"\nblend = true\n{}",
                GOOD.replace("]]", "], [20, 0, 400]]")
            ),
            "blend",
        ),
        (
            format!("{GOOD}[[segments]]\nmode = \"joint-ish\"\n"),
            "segments[0].mode",
        ),
        (
            format!("{GOOD}[[segments]]\nv_max = 0\n"),
            "segments[0].v_max",
        ),
        (format!("{GOOD}[[segments]]\n[[segments]]\n"), "segments"),
    ];
    for (text, field) in cases {
        let err = rejected(&text);
        let message = err.to_string();
        assert!(
            message.contains(&format!("`{field}`")),
            "{field}: {message}"
        );
        assert!(message.contains("bad.toml"), "names the file: {message}");
    }
    let one_point = rejected("mode = \"linear\"\nv_max = 1\na_max = 1\npoints = [[0, 0, 400]]\n");
    assert!(
        matches!(one_point, TrajectoryError::TooFewPoints { count: 1, .. }),
        "{one_point}"
    );
    let zero = rejected(&GOOD.replace("[3, 7, 3]", "[3, 0, 3]"));
    assert!(
        matches!(&zero, TrajectoryError::OutOfRange { field, value, .. } if field == "v_max[1]" && *value == 0.0),
        "{zero:?}"
    );
    let mode = rejected(&GOOD.replace("\"linear\"", "\"lin\""));
    assert!(
        matches!(&mode, TrajectoryError::UnknownChoice { value, .. } if value == "lin"),
        "{mode:?}"
    );
    assert!(matches!(
        rejected("points = [[0, 0, 4"),
        TrajectoryError::Parse { .. }
    ));
}

#[test]
fn plan_time_errors_name_the_point_and_the_option() {
    let model = igus();
    let far = GOOD
        .replace("\"linear\"", "\"joint\"")
        .replace("[10, 0, 400]", "[900, 0, 400]");
    let err = plan(&model, &parse(&far, Overrides::default())).unwrap_err();
    assert!(
        matches!(err, TrajectoryError::WaypointUnreachable { index: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("points[1]"), "{err}");
    let ok = planned(&model, GOOD, Overrides::default());
    for dt in [0.0, -1.0, f64::NAN, 1e-9] {
        let err = sample_plan(&model, &ok, dt).unwrap_err();
        assert!(err.to_string().contains("--dt"), "{err}");
    }
    // An unreachable waypoint of a linear move is not an input error: it is reported as a
    // violation of the samples that reach it.
    let far_linear = GOOD.replace("[10, 0, 400]", "[900, 0, 400]");
    let plan = planned(&model, &far_linear, Overrides::default());
    let samples = sample_plan(&model, &plan, 1e-2).unwrap();
    assert!(!validate(&plan, &samples, &DriveLimits::default()).is_clean());
}
