//! Trajectory planning, part 2: the corrected planners' limits on every sample, blends,
//! workspace checks and bad input.

mod traj_common;
use deltaspace_model::LinearGeometry;
use traj_common::*;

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

/// Bisects `[lo, hi]`, where `before` holds at `lo` and not at `hi`, for where it stops
/// holding: the upper end of the bracket after 100 halvings.
fn boundary(mut lo: f64, mut hi: f64, before: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if before(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    hi
}

/// Asserts that `first`, found on samples `dt` apart, is the first sample at or after the
/// time `plan`'s first segment passes fraction `u` of its path.
fn assert_caught_where_it_crosses(plan: &Plan, u: f64, first: &Violation, dt: f64) {
    let profile = plan.segments[0].profile;
    let t_hi = boundary(0.0, profile.t_total, |t| profile.eval(t).position < u);
    assert!(
        first.t >= t_hi - 1e-9 && first.t < t_hi + dt,
        "caught at {} s, crossing at {t_hi} s",
        first.t
    );
}

#[test]
fn linear_move_through_an_unreachable_region_is_caught_at_the_right_time() {
    let model = igus();
    // Both ends have carriage 1 at 3 mm, just inside stroke_min = 0. The q1 = 3 surface is a
    // sphere bulging into the workspace, so the straight chord between them dips above it.
    let a = fk(&model, [3.0, 20.0, 120.0]).unwrap();
    let b = fk(&model, [3.0, 120.0, 20.0]).unwrap();
    assert!(evaluate(&model, a).reachable && evaluate(&model, b).reachable);
    let q1 = |u: f64| {
        leg_root(model.linear().unwrap(), 0, a.lerp(b, u))
            .q
            .unwrap()
    };
    assert!(
        q1(0.5) < 0.0,
        "the middle is above the stroke end: q1 = {}",
        q1(0.5)
    );
    let crossing = boundary(0.0, 0.5, |u| q1(u) >= 0.0);
    let plan = planned(
        &model,
        &two_points("trapezoid", "linear", a, b, "v_max = 20\na_max = 50"),
        Overrides::default(),
    );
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
    assert_caught_where_it_crosses(&plan, crossing, &first, dt);
}

#[test]
fn joint_move_whose_curved_path_leaves_the_workspace_is_caught() {
    // The igus with rails lengthened to 300 mm: far down the rails a rod can swing past
    // perpendicular to its rail, which the preset's 146.8 mm stroke never allows.
    let mut geometry = LinearGeometry::igus_delta_360();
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
        let p = deltaspace_model::sphere_intersection(&model, q).unwrap();
        let linear = model.linear().unwrap();
        rod_vector(linear, 0, p, q[0]).dot(linear.rail[0])
    };
    // Rod 1 is back on the IK side further on (u ≈ 0.85), so bracket the first crossing only.
    let (lo, hi) = (0.0, 0.825);
    assert!(along_rail(lo) > 0.0 && along_rail(hi) < 0.0);
    let crossing = boundary(lo, hi, |u| along_rail(u) > 0.0);
    assert_caught_where_it_crosses(&plan, crossing, &first, dt);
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
        let labels = deltaspace_map::trajectory::plot_velocity::FigureLabels {
            robot: "igus",
            planner: plan.planner.name(),
            joint: deltaspace_map::trajectory::joint_units(
                deltaspace_model::Architecture::LinearDelta,
            ),
        };
        let report = report::build(
            &labels,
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
