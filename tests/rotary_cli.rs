//! Every command on a rotary robot, through the binary: joint values in degrees at the
//! interface (DESIGN §7), torques in N·m, the joint-map route converging on the IK map, and
//! rotary robot files' bad input refused naming the field, the value and the range.

mod common;

use common::{deltaspace, ok, stderr};
use deltaspace_model::{
    ik, rotary_inverse_dynamics, Friction, Geometry, Model, Point, RodModel, State,
};

fn json(output: &std::process::Output) -> serde_json::Value {
    serde_json::from_str(&ok(output)).unwrap()
}

fn irb() -> Model {
    Model::new(&Geometry::preset("irb360-class").unwrap()).unwrap()
}

#[test]
fn ik_and_fk_speak_degrees_and_invert_each_other() {
    let ik_run = json(&deltaspace(&[
        "ik",
        "--robot",
        "irb360-class",
        "--json",
        "120",
        "-80",
        "760",
    ]));
    let q: Vec<f64> = serde_json::from_value(ik_run["q_deg"].clone()).unwrap();
    assert!(ik_run.get("q_mm").is_none(), "{ik_run}");
    let reference = ik(&irb(), Point::new(120.0, -80.0, 760.0)).unwrap();
    for leg in 0..3 {
        assert!(
            (q[leg] - reference[leg]).abs() < 1e-12,
            "{q:?} {reference:?}"
        );
    }
    let args: Vec<String> = q.iter().map(|v| format!("{v:.12}")).collect();
    let fk_run = json(&deltaspace(&[
        "fk",
        "--robot",
        "irb360-class",
        "--json",
        &args[0],
        &args[1],
        &args[2],
    ]));
    let p: Vec<f64> = serde_json::from_value(fk_run["point_mm"].clone()).unwrap();
    let back = Point::new(p[0], p[1], p[2]) - Point::new(120.0, -80.0, 760.0);
    assert!(back.length() < 1e-8, "FK∘IK off by {back:?}");
    // Outside the joint range: refused, in degrees.
    let out = deltaspace(&["fk", "--robot", "irb360-class", "120", "0", "0"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("joint range"), "{}", stderr(&out));
}

#[test]
fn forces_are_torques_in_newton_metres() {
    let run = json(&deltaspace(&[
        "forces",
        "--robot",
        "irb360-class",
        "--p",
        "50,20,780",
        "--v",
        "300,0,-200",
        "--a",
        "0,4000,1000",
        "--json",
    ]));
    let torques: Vec<f64> = serde_json::from_value(run["torques_nm"].clone()).unwrap();
    assert!(
        run.get("forces_n").is_none() && run.get("q_deg").is_some(),
        "{run}"
    );
    let Some(Geometry::Rotary(geometry)) = Geometry::preset("irb360-class") else {
        panic!("a rotary preset")
    };
    let model = irb();
    let state = State {
        p: Point::new(50.0, 20.0, 780.0),
        v: Point::new(300.0, 0.0, -200.0),
        a: Point::new(0.0, 4000.0, 1000.0),
    };
    let reference = rotary_inverse_dynamics(
        model.rotary().unwrap(),
        &geometry.masses.unwrap(),
        Friction::default(),
        &state,
        RodModel::Exact,
    )
    .unwrap();
    for leg in 0..3 {
        assert!(
            (torques[leg] - reference.effort[leg]).abs()
                <= 1e-12 * reference.effort[leg].abs().max(1.0),
            "{torques:?} against {:?}",
            reference.effort
        );
    }
    // The batch's columns are DESIGN §9's: T1,T2,T3 (N·m) on a rotary delta.
    let input = std::env::temp_dir().join(format!(
        "deltaspace-rotary-forces-{}.csv",
        std::process::id()
    ));
    std::fs::write(
        &input,
        "x,y,z,vx,vy,vz,ax,ay,az\n50,20,780,300,0,-200,0,4000,1000\n",
    )
    .unwrap();
    let batch = ok(&deltaspace(&[
        "forces",
        "--robot",
        "irb360-class",
        "--input",
        input.to_str().unwrap(),
    ]));
    std::fs::remove_file(&input).unwrap();
    let header = batch.lines().next().unwrap();
    assert_eq!(
        header,
        "x,y,z,vx,vy,vz,ax,ay,az,T1,T2,T3,leg1,leg2,leg3,power_w,error"
    );
    let row: Vec<f64> = batch
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .take(12)
        .map(|v| v.parse().unwrap())
        .collect();
    for leg in 0..3 {
        assert!(
            (row[9 + leg] - torques[leg]).abs() <= 1e-6 * torques[leg].abs().max(1.0),
            "{row:?}"
        );
    }
}

#[test]
fn the_joint_map_route_converges_on_the_ik_map() {
    if !common::has_gpu() {
        return;
    }
    let out =
        std::env::temp_dir().join(format!("deltaspace-rotary-jointmap-{}", std::process::id()));
    let mut coverage = Vec::new();
    for steps in ["24", "48", "96"] {
        let run = json(&deltaspace(&[
            "jointmap",
            "--robot",
            "klipper-rotary-delta",
            "--steps",
            steps,
            "--step",
            "8",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]));
        assert_eq!(run["fk_outside_ik"], 0, "{steps}: {run}");
        assert_eq!(run["joint_unit"], "deg", "{run}");
        coverage.push(run["coverage"].as_f64().unwrap());
    }
    eprintln!("coverage at 24, 48, 96 steps: {coverage:?}");
    assert!(
        coverage[0] < coverage[1] && coverage[1] < coverage[2],
        "{coverage:?}"
    );
    assert!(coverage[2] > 0.97, "{coverage:?}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_rotary_trajectory_reports_arm_speeds_and_torques() {
    let out = std::env::temp_dir().join(format!("deltaspace-rotary-traj-{}", std::process::id()));
    let waypoints = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/rotary-pick.toml");
    let text = ok(&deltaspace(&[
        "traj",
        "--robot",
        "irb360-class",
        "--waypoints",
        waypoints,
        "--dt",
        "0.0002",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(text.contains("deg/s") && text.contains("N·m"), "{text}");
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let (header, rows) = common::parse_csv(&csv);
    for column in ["q1_deg", "qd1_deg_s", "qdd3_deg_s2", "T1", "T3"] {
        assert!(header.iter().any(|h| h == column), "{column}: {header:?}");
    }
    // The Jacobian's arm rates against central differences of the sampled angles.
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (t, q, qd) = (at("t_s"), at("q2_deg"), at("qd2_deg_s"));
    let value = |row: &Vec<String>, column: usize| row[column].parse::<f64>().unwrap();
    let mut worst: f64 = 0.0;
    for window in rows.windows(3) {
        if window
            .iter()
            .any(|row| row[at("segment")] != window[1][at("segment")])
        {
            continue;
        }
        let dt = value(&window[2], t) - value(&window[0], t);
        let difference = (value(&window[2], q) - value(&window[0], q)) / dt;
        worst = worst.max((difference - value(&window[1], qd)).abs());
    }
    // dt = 0.2 ms, arm accelerations below 3e3 deg/s²: a central difference is within
    // a·dt ≈ 0.6 deg/s across an acceleration step, and far closer elsewhere.
    assert!(worst < 1.0, "|J·v − dq/dt| up to {worst} deg/s");
    std::fs::remove_dir_all(&out).ok();
}

/// Writes `text` to a temporary robot file and runs `ik` on it; the run must fail with
/// each of `needles` in its message.
fn refused(text: &str, needles: &[&str]) {
    let path = std::env::temp_dir().join(format!(
        "deltaspace-rotary-bad-{}-{}.toml",
        std::process::id(),
        needles[0].len() * 7919 + text.len()
    ));
    std::fs::write(&path, text).unwrap();
    let out = deltaspace(&["ik", "--robot", path.to_str().unwrap(), "0", "0", "300"]);
    let message = stderr(&out);
    assert!(!out.status.success(), "accepted: {text}");
    for needle in needles {
        assert!(message.contains(needle), "{needle}: {message}");
    }
    std::fs::remove_file(&path).ok();
}

const ROTARY: &str = "architecture = \"rotary-delta\"\nbase_radius = 120\neffector_radius = 40\n\
    upper_arm_length = 150\nrod_length = 320\nazimuths_deg = [90, 210, 330]\n";

#[test]
fn bad_rotary_robot_files_are_refused_naming_the_field() {
    // The good file itself runs.
    let good = format!("{ROTARY}joint_min_deg = -60\njoint_max_deg = 100\n");
    let path = std::env::temp_dir().join(format!(
        "deltaspace-rotary-good-{}.toml",
        std::process::id()
    ));
    std::fs::write(&path, &good).unwrap();
    ok(&deltaspace(&[
        "ik",
        "--robot",
        path.to_str().unwrap(),
        "0",
        "0",
        "300",
    ]));
    std::fs::remove_file(&path).ok();
    // A rotary key missing.
    refused(
        &format!("{ROTARY}joint_min_deg = -60\n"),
        &["joint_max_deg"],
    );
    // A linear-only key in a rotary file, and a rotary key in a linear one.
    refused(
        &format!("{ROTARY}joint_min_deg = -60\njoint_max_deg = 100\nstroke_min = 0\n"),
        &["stroke_min"],
    );
    refused(
        "base_radius = 200\neffector_radius = 40\nrod_length = 300\nrail_angle_deg = 90\n\
         azimuths_deg = [90, 210, 330]\nstroke_min = 0\nstroke_max = 300\njoint_min_deg = 0\n",
        &["joint_min_deg"],
    );
    // Limits outside (−180, 180], and min ≥ max.
    refused(
        &format!("{ROTARY}joint_min_deg = -180\njoint_max_deg = 100\n"),
        &["joint_min_deg = -180", "(−180, 180]"],
    );
    refused(
        &format!("{ROTARY}joint_min_deg = -60\njoint_max_deg = 181\n"),
        &["joint_max_deg = 181", "(−180, 180]"],
    );
    refused(
        &format!("{ROTARY}joint_min_deg = 50\njoint_max_deg = 50\n"),
        &["joint_max_deg = 50", "joint_min_deg = 50"],
    );
    // An architecture neither form knows.
    refused(
        "architecture = \"scara\"\nbase_radius = 1\n",
        &["architecture", "scara", "rotary-delta"],
    );
}

#[test]
fn a_rotary_sweep_takes_rotary_fields_only() {
    let dir = std::env::temp_dir().join(format!("deltaspace-rotary-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("spec.toml");
    let write = |params: &str| {
        std::fs::write(
            &spec,
            format!(
                "robot = \"klipper-rotary-delta\"\nstep = 10.0\ncylinder_diameter = 200.0\n\
                 [params]\n{params}\n[objective]\nmaximise = \"cylinder_at_diameter.height_mm\"\n"
            ),
        )
        .unwrap();
    };
    write("rail_angle_deg = [80, 90]");
    let out = deltaspace(&[
        "sweep",
        "--spec",
        spec.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    assert!(!out.status.success());
    let message = stderr(&out);
    assert!(
        message.contains("rail_angle_deg") && message.contains("upper_arm_length"),
        "{message}"
    );
    write("upper_arm_length = [160, 170, 180]\njoint_max_deg = [90, 102]");
    let text = ok(&deltaspace(&[
        "sweep",
        "--spec",
        spec.to_str().unwrap(),
        "--backend",
        "cpu",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]));
    assert!(text.contains("6 designs"), "{text}");
    let best = std::fs::read_to_string(dir.join("out").join("best.toml")).unwrap();
    assert!(best.contains("architecture = \"rotary-delta\""), "{best}");
    std::fs::remove_dir_all(&dir).ok();
}
