//! `deltaspace forces` (DESIGN §8, §9), the built binary: one state as text and JSON, checked
//! against `inverse_dynamics` and against the statics of the lumped model. Batches, the
//! payload's precedence and refusals are in tests/cli_forces_batch.rs.

use deltaspace_model::{rod_vector, Friction, Masses, Model, Point, RodModel};

mod cli_forces_common;
mod common;
use cli_forces_common::{
    assert_close, forces, igus_file, igus_masses, json_of, reference, state, triple,
};
use common::{igus, Run};

/// g in m/s², for forces in N from masses in kg.
const G: f64 = 9.81;

/// The values of `name = VALUE unit` in the text output, in order.
fn text_values(text: &str, name: &str) -> Vec<f64> {
    text.split_whitespace()
        .collect::<Vec<_>>()
        .windows(3)
        .filter(|words| words[0] == name && words[1] == "=")
        .map(|words| words[2].parse().unwrap())
        .collect()
}

#[test]
fn one_state_as_text_and_json_is_the_models_inverse_dynamics() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--p",
        "10,-20,370",
        "--v",
        "100,50,-30",
        "--a",
        "500,-200,1000",
    ];
    let expected = reference(
        &igus_masses(),
        Friction::default(),
        &state(
            [10.0, -20.0, 370.0],
            [100.0, 50.0, -30.0],
            [500.0, -200.0, 1000.0],
        ),
        RodModel::Exact,
    );
    // Not a trivial state: every leg moves, and the power is not zero.
    assert!(expected.power_w.abs() > 1e-3 && expected.q_dot.iter().all(|q| q.abs() > 1.0));
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let value = json_of(&forces(dir.path(), &with_json));
    assert_close(&triple(&value, "forces_n"), &expected.effort, 1e-12);
    assert_close(&triple(&value, "leg_forces_n"), &expected.leg_force, 1e-12);
    assert_close(
        &[value["power_w"].as_f64().unwrap()],
        &[expected.power_w],
        1e-12,
    );
    assert_close(&triple(&value, "q_mm"), &expected.q, 1e-12);
    assert_close(&triple(&value, "q_dot_mm_s"), &expected.q_dot, 1e-12);
    assert_eq!(value["rod_model"], "exact");
    assert_eq!(value["payload_kg"], 0.0);
    // −0 kg is read as 0 kg (printed "-0" before).
    let mut negative_zero = with_json.clone();
    negative_zero.extend(["--payload", "-0"]);
    let run = forces(dir.path(), &negative_zero);
    assert_eq!(json_of(&run)["payload_kg"].to_string(), "0.0");
    assert_eq!(value["friction"]["coulomb_n"], 0.0);
    assert_eq!(value["robot"], "igus-delta-360");

    let run = forces(dir.path(), &args);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let text = &run.stdout;
    let efforts = ["F1", "F2", "F3"].map(|name| text_values(text, name)[0]);
    let legs = ["leg1", "leg2", "leg3"].map(|name| text_values(text, name)[0]);
    assert_close(&efforts, &expected.effort, 1e-5);
    assert_close(&legs, &expected.leg_force, 1e-5);
    assert_close(&text_values(text, "power"), &[expected.power_w], 1e-5);
    assert!(text.contains("rod model exact"), "{text}");
    // The comparison can fail: another state's forces are not these.
    let other = reference(
        &igus_masses(),
        Friction::default(),
        &state([10.0, -20.0, 370.0], [0.0; 3], [0.0; 3]),
        RodModel::Exact,
    );
    assert!((other.effort[0] - efforts[0]).abs() > 1e-3);
}

#[test]
fn friction_comes_from_the_robots_actuators() {
    let dir = tempfile::tempdir().unwrap();
    let robot = igus_file(dir.path(), "rubbing.toml", &|toml| {
        toml + "\n[actuators]\nviscous_n_s_per_mm = 0.01\ncoulomb_n = 0.5\n"
    });
    let p = [0.0, 30.0, 390.0];
    let v = [0.0, 0.0, 200.0];
    let run = forces(
        dir.path(),
        &[
            "--robot", &robot, "--p", "0,30,390", "--v", "0,0,200", "--json",
        ],
    );
    let value = json_of(&run);
    let friction = Friction {
        viscous: 0.01,
        coulomb: 0.5,
    };
    let expected = reference(
        &igus_masses(),
        friction,
        &state(p, v, [0.0; 3]),
        RodModel::Exact,
    );
    let frictionless = reference(
        &igus_masses(),
        Friction::default(),
        &state(p, v, [0.0; 3]),
        RodModel::Exact,
    );
    assert_close(&triple(&value, "forces_n"), &expected.effort, 1e-12);
    assert_eq!(value["friction"]["viscous_n_s_per_mm"], 0.01);
    assert_eq!(value["friction"]["coulomb_n"], 0.5);
    // Each carriage moves, so friction adds c·q̇ + F_c·sign(q̇) to its effort.
    for leg in 0..3 {
        let rate = expected.q_dot[leg];
        let added = expected.effort[leg] - frictionless.effort[leg];
        assert!(rate.abs() > 1.0, "{rate}");
        assert!(
            (added - (0.01 * rate + 0.5 * rate.signum())).abs() < 1e-9,
            "{added}"
        );
    }
}

/// Static equilibrium, written from scratch for the lumped model (massless rod pairs, half of
/// each rod on its carriage and half on the platform), at rest at `p`: the platform hangs
/// from its rods, Σ Tᵢρ̂ᵢ = M·g·ẑ; each carriage holds its weight and its rod's pull along
/// its rail, Fᵢ = −(m_s + m_rod)·g·(ẑ·wᵢ) − Tᵢ(ρ̂ᵢ·wᵢ).
fn statics_mismatch(model: &Model, masses: &Masses, p: [f64; 3], run: &Run) -> Result<(), String> {
    let value = json_of(run);
    let effort = triple(&value, "forces_n");
    let tension = triple(&value, "leg_forces_n");
    let q = triple(&value, "q_mm");
    let p = Point::from_array(p);
    let platform = masses.platform_kg + masses.payload_kg + 3.0 * masses.rod_kg;
    let linear = model.linear().expect("a linear delta");
    let mut hanging = Point::ZERO;
    for leg in 0..3 {
        let rod = rod_vector(linear, leg, p, q[leg]).normalize();
        hanging += tension[leg] * rod;
        let w = linear.rail[leg];
        let held = -(masses.slider_kg + masses.rod_kg) * G * w.z - tension[leg] * rod.dot(w);
        if (held - effort[leg]).abs() > 1e-9 {
            return Err(format!(
                "leg {}: effort {} vs statics {held}",
                leg + 1,
                effort[leg]
            ));
        }
    }
    let weight = Point::Z * platform * G;
    if (hanging - weight).length() > 1e-9 {
        return Err(format!("rods hold {hanging}, the platform weighs {weight}"));
    }
    Ok(())
}

#[test]
fn at_rest_the_forces_hold_the_weight() {
    let dir = tempfile::tempdir().unwrap();
    let model = igus();
    let masses = igus_masses();
    let on_axis = |rods: &str| {
        forces(
            dir.path(),
            &["--p", "0,0,380", "--rod-model", rods, "--json"],
        )
    };
    let lumped = on_axis("lumped");
    statics_mismatch(&model, &masses, [0.0, 0.0, 380.0], &lumped).unwrap();
    let value = json_of(&lumped);
    let (effort, tension) = (triple(&value, "forces_n"), triple(&value, "leg_forces_n"));
    // On the axis the legs are alike: three equal forces, the rods in tension.
    assert_close(&effort, &[effort[0]; 3], 1e-12);
    assert_close(&tension, &[tension[0]; 3], 1e-12);
    assert!(tension[0] > 0.0, "{tension:?}");
    // Off the axis too, with a payload.
    let off = forces(
        dir.path(),
        &[
            "--p",
            "30,-20,400",
            "--payload",
            "0.4",
            "--rod-model",
            "lumped",
            "--json",
        ],
    );
    let heavy = Masses {
        payload_kg: 0.4,
        ..masses
    };
    statics_mismatch(&model, &heavy, [30.0, -20.0, 400.0], &off).unwrap();
    // The check can fail: the payload left out, or the exact model's leg forces (whose rods
    // carry their own weight), are not in balance with the lumped statics.
    assert!(statics_mismatch(&model, &masses, [30.0, -20.0, 400.0], &off).is_err());
    let exact = on_axis("exact");
    assert!(statics_mismatch(&model, &masses, [0.0, 0.0, 380.0], &exact).is_err());
    // At rest a uniform rod's weight rests half on each end, so the exact efforts are the
    // lumped ones; each exact pair's tension is less by its own weight's share along it.
    let exact = json_of(&exact);
    assert_close(&triple(&exact, "forces_n"), &effort, 1e-12);
    let q = triple(&exact, "q_mm");
    for leg in 0..3 {
        let rod = rod_vector(
            model.linear().unwrap(),
            leg,
            Point::new(0.0, 0.0, 380.0),
            q[leg],
        )
        .normalize();
        let expected = tension[leg] - 2.0 * masses.rod_kg * 0.5 * G * rod.z;
        assert_close(&[triple(&exact, "leg_forces_n")[leg]], &[expected], 1e-9);
    }
}

#[test]
fn lumped_rods_differ_from_exact_ones_in_motion() {
    let dir = tempfile::tempdir().unwrap();
    let args = |rods: &'static str| {
        [
            "--p",
            "20,10,375",
            "--v",
            "300,0,-100",
            "--a",
            "0,2000,5000",
            "--rod-model",
            rods,
            "--json",
        ]
    };
    let exact = json_of(&forces(dir.path(), &args("exact")));
    let lumped = json_of(&forces(dir.path(), &args("lumped")));
    assert_eq!(lumped["rod_model"], "lumped");
    let s = state(
        [20.0, 10.0, 375.0],
        [300.0, 0.0, -100.0],
        [0.0, 2000.0, 5000.0],
    );
    let masses = igus_masses();
    let want_lumped = reference(&masses, Friction::default(), &s, RodModel::Lumped);
    let want_exact = reference(&masses, Friction::default(), &s, RodModel::Exact);
    assert_close(&triple(&lumped, "forces_n"), &want_lumped.effort, 1e-12);
    assert_close(
        &triple(&lumped, "leg_forces_n"),
        &want_lumped.leg_force,
        1e-12,
    );
    assert_close(&triple(&exact, "forces_n"), &want_exact.effort, 1e-12);
    let (e, l) = (triple(&exact, "forces_n"), triple(&lumped, "forces_n"));
    assert!(
        (0..3).any(|leg| (e[leg] - l[leg]).abs() > 1e-3),
        "exact {e:?} vs lumped {l:?}"
    );
}
