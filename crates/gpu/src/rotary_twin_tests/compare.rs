//! The twin's samples against the f64 reference at the same (f32) points: each field's
//! largest error where it is comparable, and each field's pass/fail against its bound, so
//! that the same comparison can be run against a planted wrong reference and be seen to fail.

use deltaspace_model::{
    reason_bit, rotary_evaluate, rotary_leg_slacks, Point, RotaryModel, Sample, REASON_NO_SOLUTION,
};
use glam::{DVec3, Vec3};

use super::probe::RotaryProbeSample;

/// A point is in the boundary band when a step of this much along an axis changes its f64
/// reasons (mm).
pub const BAND_MM: f64 = 0.01;
/// The slack (mm) within which f32 may find no root where f64 finds one, or the reverse
/// (measured ≤ 9.5e-5 mm by crates/model/tests/rotary_f32.rs).
pub const LOST_ROOT_SLACK_MM: f64 = 1e-3;
/// Normalised det[ρ] and n_z below which the assembly-mode sign is within f32 error
/// (deltaspace_map's MODE_MARGIN for the linear delta).
pub const MODE_MARGIN: f64 = 1e-4;
/// Metrics are compared where the reference's t1 is at least this (compare.rs's near_type1).
pub const NEAR_TYPE1: f64 = 0.1;
/// σmax, σmin (relative to σmax) and lci.
pub const SIGMA_TOL: f64 = 1e-3;
/// t1, t2 (unitless).
pub const T_TOL: f64 = 1e-4;
pub const BALL_JOINT_TOL_DEG: f64 = 1e-2;
pub const MARGIN_TOL_MM: f64 = 1e-2;
/// The reach margin is held to [`MARGIN_TOL_MM`] where every leg's no-root slack is at least
/// this (mm). Nearer D = 0 its joint, cone and assembly terms carry q's error, which grows as
/// 1/√δ, times their slopes in q (up to (L_a + L_b)/max(sin θmax, 0.25) mm/rad for the cone):
/// 0.018 mm at δ ≈ 1 mm on a robot with L_a = 727, L_b = 2178 mm. There it is held to
/// [`margin_bound_mm`] instead.
pub const MARGIN_AWAY_MM: f64 = 10.0;

/// The f32 bound on |Δq| (degrees) of a leg whose no-root slack is δ mm (DESIGN §11):
/// min(0.1°, 2e-3°·(1 mm/δ)^½) + 1e-4°.
pub fn q_bound_deg(slack_mm: f64) -> f64 {
    (2e-3 / slack_mm.max(0.0).sqrt()).min(0.1) + 1e-4
}

/// The largest slope of the reach margin's terms in one arm angle, mm/rad: L_a for the joint
/// term (and for det[ρ]/L_b², each ρᵢ moving by L_a per radian), and with a cone
/// (L_a + L_b)/max(sin θmax, 0.25), the rod's end moving by L_a and the elbow's reference
/// turning with the arm.
fn margin_per_rad(model: &RotaryModel) -> f64 {
    let geometry = &model.geometry;
    let reach = geometry.upper_arm_length + geometry.rod_length;
    let cone = geometry
        .ball_joint_cone_deg
        .map_or(0.0, |deg| reach / deg.to_radians().sin().max(0.25));
    geometry.upper_arm_length.max(cone)
}

/// The reach margin's f32 bound at a point whose legs' nearest no-root slack is δ mm:
/// MARGIN_TOL_MM plus q's bound carried by the steepest term.
pub fn margin_bound_mm(model: &RotaryModel, nearest_slack_mm: f64) -> f64 {
    MARGIN_TOL_MM + margin_per_rad(model) * q_bound_deg(nearest_slack_mm).to_radians()
}

/// The comparisons of [`Report::failures`], by name.
pub const CHECKS: [&str; 9] = [
    "reasons",
    "q",
    "sigma",
    "lci",
    "t1/t2",
    "ball_joint",
    "stroke_margin",
    "reach_margin",
    "reach_margin near D = 0",
];

/// Largest errors over a set of samples, with the counts behind them.
#[derive(Debug, Default, Clone)]
pub struct Report {
    pub points: usize,
    pub reachable: usize,
    /// Samples whose reason bits differ, and those of them outside the band.
    pub reason_mismatches: usize,
    pub mismatches_outside_band: usize,
    /// One such sample: (point, reference reasons, twin reasons).
    pub first_outside_band: Option<(DVec3, u16, u32)>,
    pub legs_compared: usize,
    pub max_dq_deg: f64,
    /// max |Δq| / q_bound_deg(δ).
    pub max_dq_of_bound: f64,
    /// Where max_dq_of_bound was found: (point, leg, its no-root slack mm, |Δq|°).
    pub worst_q: Option<(DVec3, usize, f64, f64)>,
    /// Max |Δq| of legs at least 1 mm from D = 0, degrees.
    pub max_dq_away_deg: f64,
    pub metrics_compared: usize,
    /// max |Δσmax|, |Δσmin| over σmax.
    pub max_dsigma_rel: f64,
    pub max_dlci: f64,
    pub max_dt1: f64,
    pub max_dt2: f64,
    pub max_dball_joint_deg: f64,
    /// |Δ stroke_margin| over the bound of the leg nearest D = 0.
    pub max_dstroke_of_bound: f64,
    pub max_dstroke_deg: f64,
    pub margins_compared: usize,
    /// |Δ reach_margin| where every leg is ≥ MARGIN_AWAY_MM from D = 0, mm.
    pub max_dmargin_mm: f64,
    /// Where max_dmargin_mm was found: (point, reference, twin).
    pub worst_margin: Option<(DVec3, f64, f32)>,
    /// The same over every sample, and as a fraction of [`margin_bound_mm`].
    pub max_dmargin_anywhere_mm: f64,
    pub max_dmargin_of_bound: f64,
}

impl Report {
    /// The comparisons that fail their bounds, by name (empty: the twin agrees).
    pub fn failures(&self) -> Vec<&'static str> {
        let passes = [
            self.mismatches_outside_band == 0,
            self.max_dq_of_bound <= 1.0,
            self.max_dsigma_rel <= SIGMA_TOL,
            self.max_dlci <= SIGMA_TOL,
            self.max_dt1 <= T_TOL && self.max_dt2 <= T_TOL,
            self.max_dball_joint_deg <= BALL_JOINT_TOL_DEG,
            self.max_dstroke_of_bound <= 1.0,
            self.max_dmargin_mm <= MARGIN_TOL_MM,
            self.max_dmargin_of_bound <= 1.0,
        ];
        CHECKS
            .iter()
            .zip(passes)
            .filter(|(_, passes)| !passes)
            .map(|(name, _)| *name)
            .collect()
    }

    /// Enough of each kind compared for a bound to mean something.
    pub fn assert_covered(&self, points: usize) {
        assert!(self.points >= points, "{self:#?}");
        assert!(self.legs_compared >= points, "{self:#?}");
        assert!(self.metrics_compared >= points / 10, "{self:#?}");
        assert!(self.margins_compared >= points / 2, "{self:#?}");
    }

    pub fn merge(&mut self, other: &Report) {
        self.points += other.points;
        self.reachable += other.reachable;
        self.reason_mismatches += other.reason_mismatches;
        self.mismatches_outside_band += other.mismatches_outside_band;
        self.first_outside_band = self.first_outside_band.or(other.first_outside_band);
        if other.max_dq_of_bound > self.max_dq_of_bound {
            self.worst_q = other.worst_q;
        }
        if other.max_dmargin_mm > self.max_dmargin_mm {
            self.worst_margin = other.worst_margin;
        }
        self.legs_compared += other.legs_compared;
        self.metrics_compared += other.metrics_compared;
        self.margins_compared += other.margins_compared;
        let pairs = [
            (&mut self.max_dq_deg, other.max_dq_deg),
            (&mut self.max_dq_of_bound, other.max_dq_of_bound),
            (&mut self.max_dq_away_deg, other.max_dq_away_deg),
            (&mut self.max_dsigma_rel, other.max_dsigma_rel),
            (&mut self.max_dlci, other.max_dlci),
            (&mut self.max_dt1, other.max_dt1),
            (&mut self.max_dt2, other.max_dt2),
            (&mut self.max_dball_joint_deg, other.max_dball_joint_deg),
            (&mut self.max_dstroke_of_bound, other.max_dstroke_of_bound),
            (&mut self.max_dstroke_deg, other.max_dstroke_deg),
            (&mut self.max_dmargin_mm, other.max_dmargin_mm),
            (
                &mut self.max_dmargin_anywhere_mm,
                other.max_dmargin_anywhere_mm,
            ),
            (&mut self.max_dmargin_of_bound, other.max_dmargin_of_bound),
        ];
        for (mine, theirs) in pairs {
            *mine = mine.max(theirs);
        }
    }
}

/// |a − b|, NaN as +∞ (a NaN on either side is a disagreement).
fn delta(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    if d.is_nan() {
        f64::INFINITY
    } else {
        d
    }
}

/// Whether the f64 reasons at `p` are within f32 reach of changing: a step of BAND_MM along
/// an axis changes them, a leg is within LOST_ROOT_SLACK_MM of D = 0, or (every leg solved)
/// the assembly-mode signs are within MODE_MARGIN of 0.
pub fn in_band(model: &RotaryModel, p: Point, reference: &Sample) -> bool {
    let near_no_root = (0..3)
        .any(|leg| rotary_leg_slacks(model, leg, p).discriminant_mm.abs() < LOST_ROOT_SLACK_MM);
    near_no_root
        || near_mode_boundary(model, p, reference)
        || [DVec3::X, DVec3::Y, DVec3::Z]
            .into_iter()
            .flat_map(|axis| [axis, -axis])
            .any(|step| rotary_evaluate(model, p + BAND_MM * step).reasons != reference.reasons)
}

fn near_mode_boundary(model: &RotaryModel, p: Point, sample: &Sample) -> bool {
    if (0..3).any(|leg| sample.reasons & reason_bit(leg, REASON_NO_SOLUTION) != 0) {
        return false;
    }
    let c: [DVec3; 3] =
        std::array::from_fn(|leg| model.sphere_centre(leg, sample.q[leg].to_radians()));
    let (e21, e31) = (c[1] - c[0], c[2] - c[0]);
    let rods = c.map(|centre| p - centre);
    let det = rods[0].dot(rods[1].cross(rods[2])) / model.geometry.rod_length.powi(3);
    let normal_z = e21.cross(e31).z / (e21.length() * e31.length()).max(f64::MIN_POSITIVE);
    det.abs() < MODE_MARGIN || normal_z.abs() < MODE_MARGIN
}

/// The twin's samples `gpu` at `points` against `model`'s f64 reference.
pub fn compare(model: &RotaryModel, points: &[Vec3], gpu: &[RotaryProbeSample]) -> Report {
    assert_eq!(points.len(), gpu.len());
    let mut report = Report::default();
    for (p, got) in points.iter().zip(gpu) {
        compare_one(model, p.as_dvec3(), got, &mut report);
    }
    report
}

fn compare_one(model: &RotaryModel, p: Point, got: &RotaryProbeSample, report: &mut Report) {
    let want = rotary_evaluate(model, p);
    report.points += 1;
    let slacks: [f64; 3] =
        std::array::from_fn(|leg| rotary_leg_slacks(model, leg, p).discriminant_mm);
    if got.reasons != want.reasons as u32 {
        report.reason_mismatches += 1;
        if !in_band(model, p, &want) {
            report.mismatches_outside_band += 1;
            report
                .first_outside_band
                .get_or_insert((p, want.reasons, got.reasons));
        }
    }
    for (leg, &slack) in slacks.iter().enumerate() {
        let bit = reason_bit(leg, REASON_NO_SOLUTION) as u32;
        if want.reasons as u32 & bit != 0 || got.reasons & bit != 0 {
            continue;
        }
        let difference = delta(got.q[leg] as f64, want.q[leg]);
        let difference = difference.min(360.0 - difference);
        report.legs_compared += 1;
        report.max_dq_deg = report.max_dq_deg.max(difference);
        let of_bound = difference / q_bound_deg(slack);
        if of_bound > report.max_dq_of_bound {
            report.max_dq_of_bound = of_bound;
            report.worst_q = Some((p, leg, slack, difference));
        }
        if slack >= 1.0 {
            report.max_dq_away_deg = report.max_dq_away_deg.max(difference);
        }
    }
    let margin = delta(got.reach_margin as f64, want.reach_margin);
    report.max_dmargin_anywhere_mm = report.max_dmargin_anywhere_mm.max(margin);
    let nearest_abs = slacks
        .iter()
        .map(|slack| slack.abs())
        .fold(f64::INFINITY, f64::min);
    report.max_dmargin_of_bound = report
        .max_dmargin_of_bound
        .max(margin / margin_bound_mm(model, nearest_abs));
    if nearest_abs >= MARGIN_AWAY_MM {
        report.margins_compared += 1;
        if margin > report.max_dmargin_mm {
            report.max_dmargin_mm = margin;
            report.worst_margin = Some((p, want.reach_margin, got.reach_margin));
        }
    }
    if !want.reachable || got.reasons != 0 {
        return;
    }
    report.reachable += 1;
    let nearest = slacks.iter().copied().fold(f64::INFINITY, f64::min);
    let stroke = delta(got.stroke_margin as f64, want.stroke_margin);
    report.max_dstroke_deg = report.max_dstroke_deg.max(stroke);
    report.max_dstroke_of_bound = report
        .max_dstroke_of_bound
        .max(stroke / q_bound_deg(nearest));
    if want.t1 < NEAR_TYPE1 {
        return;
    }
    report.metrics_compared += 1;
    let sigma = want.sigma_max;
    let pairs = [
        (
            &mut report.max_dsigma_rel,
            delta(got.sigma_max as f64, want.sigma_max)
                .max(delta(got.sigma_min as f64, want.sigma_min))
                / sigma,
        ),
        (&mut report.max_dlci, delta(got.lci as f64, want.lci)),
        (&mut report.max_dt1, delta(got.t1 as f64, want.t1)),
        (&mut report.max_dt2, delta(got.t2 as f64, want.t2)),
        (
            &mut report.max_dball_joint_deg,
            delta(got.ball_joint_deg as f64, want.ball_joint_deg),
        ),
    ];
    for (worst, value) in pairs {
        *worst = worst.max(value);
    }
}
