//! Trajectory planning, part 1: the seed's example against its own formulas worked by hand,
//! the corrected planner against the seed, zero-length and single-axis segments.
//! (Limits, blends, workspace checks and bad input: tests/trajectory_checks.rs.)

mod traj_common;
use traj_common::*;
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
    // A straight move from `a` to `b` at v_max = 5, a_max = 2.
    let linear = |planner: &str, b: DVec3| {
        let limits = "v_max = 5\na_max = 2";
        let text = two_points(planner, "linear", a, b, limits);
        planned(&model, &text, Overrides::default())
    };
    // Long move on z: trapezoid with Ta = v/a = 2.5 s, T = d/v + v/a = 6 + 2.5 s.
    let plan = linear("trapezoid", a + DVec3::Z * 30.0);
    let segment = &plan.segments[0];
    close(segment.profile.t_accel, 2.5, 1e-12, "Ta");
    close(segment.profile.t_total, 8.5, 1e-12, "T");
    assert_eq!(segment.v_cruise(), [0.0, 0.0, 5.0]);
    for s in sample_plan(&model, &plan, 1e-3).unwrap() {
        let p = s.p.unwrap();
        assert_eq!((p.x, p.y), (a.x, a.y), "still axes stay exactly still");
    }
    // Short move: 4 < v²/a = 12.5, a triangle with Ta = √(d/a) = √2, peak v = √(d·a).
    let plan = linear("trapezoid", a - DVec3::Y * 4.0);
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
    let seed = linear("seed", a - DVec3::Y * 4.0);
    close(
        seed.segments[0].profile.t_total,
        2.0 * 2f64.sqrt(),
        1e-12,
        "seed triangle",
    );
}
