//! The twin's evaluation against the f64 reference: 1 008 000 points over 21 robots, every
//! field within its bound outside the boundary band; the same GPU samples against planted
//! wrong references, each caught by the comparisons it should trip; and `evaluate_pair` and
//! the summary's evaluation giving `evaluate`'s bits.

use std::sync::OnceLock;

use deltaspace_model::{RotaryGeometry, RotaryModel};
use glam::Vec3;

use super::compare::{compare, Report, CHECKS};
use super::inputs::{models, points, SplitMix};
use super::probe;
use super::probe::{RotaryProbeSample, Variant};

const RANDOM_ROBOTS: usize = 20;
const POINTS_PER_ROBOT: usize = 48_000;

/// One robot's points and the twin's samples at them.
struct Run {
    model: RotaryModel,
    points: Vec<Vec3>,
    gpu: Vec<RotaryProbeSample>,
}

/// Every robot's run, evaluated once and shared by the tests; `None` skips the caller.
#[track_caller]
fn runs() -> Option<&'static [Run]> {
    let probe = probe()?;
    static RUNS: OnceLock<Vec<Run>> = OnceLock::new();
    Some(RUNS.get_or_init(|| {
        let mut rng = SplitMix::new(50);
        models(40, RANDOM_ROBOTS)
            .into_iter()
            .map(|model| {
                let points = points(&model, &mut rng, POINTS_PER_ROBOT);
                let gpu = probe.evaluate(&model, &points, Variant::FULL).unwrap();
                Run { model, points, gpu }
            })
            .collect()
    }))
}

/// Every run against `reference(run's model)`, merged.
fn compare_all(runs: &[Run], reference: impl Fn(&RotaryModel) -> RotaryModel) -> Report {
    let mut total = Report::default();
    for run in runs {
        total.merge(&compare(&reference(&run.model), &run.points, &run.gpu));
    }
    total
}

#[test]
fn the_twin_evaluates_as_the_f64_reference() {
    let Some(runs) = runs() else { return };
    let mut total = Report::default();
    for (index, run) in runs.iter().enumerate() {
        let report = compare(&run.model, &run.points, &run.gpu);
        eprintln!(
            "robot {index}: reachable {}, mismatches {} ({} outside the band), |Δq| {:.2e}° \
             ({:.2} of the bound), |Δσ|/σmax {:.2e}, |Δlci| {:.2e}, |Δmargin| {:.2e} mm",
            report.reachable,
            report.reason_mismatches,
            report.mismatches_outside_band,
            report.max_dq_deg,
            report.max_dq_of_bound,
            report.max_dsigma_rel,
            report.max_dlci,
            report.max_dmargin_mm
        );
        total.merge(&report);
    }
    eprintln!("rotary twin against f64, all robots: {total:#?}");
    assert_eq!(runs.len(), RANDOM_ROBOTS + 1);
    total.assert_covered(1_000_000);
    assert_eq!(total.failures(), Vec::<&str>::new(), "{total:#?}");
}

/// `geometry` changed by `change`, as a model.
fn planted(model: &RotaryModel, change: impl Fn(&mut RotaryGeometry)) -> RotaryModel {
    let mut geometry = model.geometry.clone();
    change(&mut geometry);
    RotaryModel::new(&geometry).expect("a planted geometry stays valid")
}

/// The same GPU samples against references that are wrong by a little: a rod 0.01 mm longer
/// trips every comparison; a joint range 0.05° wider at its low end trips exactly those that
/// read the range (the reasons, the joint and reach margins, and the ball-joint angle, whose
/// home pose is mid-range) and leaves q and the Jacobian's metrics alone.
#[test]
fn planted_wrong_references_are_caught() {
    let Some(runs) = runs() else { return };
    type Change = fn(&mut RotaryGeometry);
    let plants: [(&str, Change, &[&str]); 2] = [
        ("rod_length + 0.01 mm", |g| g.rod_length += 0.01, &CHECKS),
        (
            "joint_min_deg − 0.05°",
            |g| g.joint_min_deg -= 0.05,
            &[
                "reasons",
                "ball_joint",
                "stroke_margin",
                "reach_margin",
                "reach_margin near D = 0",
            ],
        ),
    ];
    for (what, change, expected) in plants {
        let report = compare_all(runs, |model| planted(model, change));
        let failures = report.failures();
        eprintln!("planted {what}: fails {failures:?}: {report:#?}");
        assert_eq!(failures, expected, "{what}: {report:#?}");
    }
}

/// `evaluate_pair` (the map kernels' CPU-adapter path) gives `evaluate`'s bits, and the
/// summary's evaluation (`full` = false) its bits but the two per-sample exports it skips.
#[test]
fn paired_and_summary_evaluations_are_evaluates() {
    let Some(runs) = runs() else { return };
    let Some(probe) = probe() else { return };
    let bits = |s: &RotaryProbeSample| bytemuck::cast::<RotaryProbeSample, [u32; 12]>(*s);
    for run in &runs[..4] {
        let paired = Variant {
            paired: true,
            full: true,
        };
        let pairs = probe.evaluate(&run.model, &run.points, paired).unwrap();
        let differ = run
            .gpu
            .iter()
            .zip(&pairs)
            .filter(|(a, b)| bits(a) != bits(b))
            .count();
        assert_eq!(differ, 0, "evaluate_pair differs from evaluate");
        let summary = Variant {
            paired: false,
            full: false,
        };
        let quick = probe.evaluate(&run.model, &run.points, summary).unwrap();
        for (full, quick) in run.gpu.iter().zip(&quick) {
            let expected = RotaryProbeSample {
                reach_margin: 0.0,
                ball_joint_deg: 0.0,
                ..*full
            };
            assert_eq!(bits(&expected), bits(quick), "summary evaluation");
        }
    }
    // Caught: a sample with one field changed.
    let changed = RotaryProbeSample {
        t2: runs[0].gpu[0].t2 + 1.0,
        ..runs[0].gpu[0]
    };
    assert_ne!(bits(&changed), bits(&runs[0].gpu[0]));
}
