//! Joint values at their limits survive FK then IK (and IK then FK): the round-off of about
//! 1e-13 mm that the trip leaves is forgiven to LIMIT_ROUNDOFF of the rod length, so that FK's own output is
//! reachable, and a pose at a limit is not drawn red as "0.0 mm below stroke_min 0 mm".

mod common;

use deltaspace_map::figures::{resolve_pose, PoseRequest};
use deltaspace_model::{fk, ik, Geometry, Model, LIMIT_ROUNDOFF};

fn model(name: &str) -> Model {
    Model::new(&Geometry::preset(name).unwrap()).unwrap()
}

#[test]
fn joint_values_at_their_limits_survive_fk_then_ik() {
    for name in [
        "igus-delta-360",
        "kossel-mini",
        "irb360-class",
        "klipper-rotary-delta",
    ] {
        let model = model(name);
        let (low, high) = model.joint_range();
        let mid = 0.5 * (low + high);
        // One leg at a time at each limit, the others mid-range, then all three at a limit.
        let mut cases = Vec::new();
        for leg in 0..3 {
            for limit in [low, high] {
                let mut q = [mid; 3];
                q[leg] = limit;
                cases.push(q);
            }
        }
        cases.push([low; 3]);
        cases.push([high; 3]);
        let mut tested = 0;
        for q in cases {
            // Not every combination assembles (FK may have no platform there, or a cone);
            // those that do must come back.
            let Ok(p) = fk(&model, q) else { continue };
            tested += 1;
            let back = ik(&model, p).unwrap_or_else(|err| panic!("{name}: ik(fk({q:?})): {err}"));
            for leg in 0..3 {
                assert!(
                    (back[leg] - q[leg]).abs() <= 1e-9,
                    "{name}: {q:?} came back as {back:?}"
                );
            }
            fk(&model, back).unwrap_or_else(|err| panic!("{name}: fk(ik(p)) of {q:?}: {err}"));
            let pose = resolve_pose(&model, PoseRequest::Joints(q), "--q").unwrap();
            assert!(!pose.violates(), "{name} at {q:?}: {:?}", pose.violations);
        }
        assert!(tested >= 2, "{name}: only {tested} cases assemble");
    }
}

/// The tolerance is round-off only: a joint value a micrometre past a limit is refused (and
/// tests/reference_cases.rs refuses one a nanometre past).
#[test]
fn a_micrometre_past_a_limit_is_still_refused() {
    const { assert!(LIMIT_ROUNDOFF <= 1e-9) };
    let model = model("igus-delta-360");
    let (low, high) = model.joint_range();
    let mid = 0.5 * (low + high);
    for q in [[low - 1e-3, mid, mid], [mid, high + 1e-3, mid]] {
        let err = fk(&model, q).expect_err("past the stroke");
        assert!(err.to_string().contains("outside the stroke"), "{err}");
    }
    let p = fk(&model, [low, mid, mid]).unwrap();
    // Lower the platform along leg 1's rail direction a little: its carriage goes past 0.
    let below = ik(&model, deltaspace_model::Point::new(p.x, p.y, p.z - 1e-3));
    let above = ik(&model, deltaspace_model::Point::new(p.x, p.y, p.z + 1e-3));
    assert!(
        below.is_err() != above.is_err(),
        "one side of the limit is refused: {below:?} {above:?}"
    );
}

/// `ik` of FK's own output at the stroke's top succeeds; its metrics are null there, since
/// the evaluation keeps the maps' exact test.
#[test]
fn the_cli_inverts_fk_at_a_limit() {
    let model = model("igus-delta-360");
    let p = fk(&model, [0.0; 3]).unwrap();
    let [x, y, z] = p.to_array().map(|c| format!("{c:?}"));
    let out = common::deltaspace(&["ik", "--json", "--", &x, &y, &z]);
    let json: serde_json::Value = serde_json::from_str(&common::ok(&out)).unwrap();
    let q: Vec<f64> = serde_json::from_value(json["q_mm"].clone()).unwrap();
    assert!(q.iter().all(|v| v.abs() < 1e-9), "{json}");
    assert!(json["lci"].is_null(), "{json}");
}
