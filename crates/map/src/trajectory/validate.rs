//! Checks every commanded sample against the robot: reachable and within stroke, drive
//! speed and acceleration within `joint_v_max`/`joint_a_max`, lci at or above `--min-lci`,
//! the segment's own per-axis limits (which the seed's synchronisation can break), and, where
//! the robot has masses, each actuator's effort within `[actuators] force_max_n` and each leg's
//! tension within `[actuators] ball_joint_preload_n`.

use deltaspace_model::Forces;

use super::plan::Plan;
use super::sample::{OutReason, Reach, TrajSample};
use super::spec::{Mode, Planner};

/// Limits a limit counts as broken beyond: rounding in the profile arithmetic, not slack.
const RELATIVE_TOLERANCE: f64 = 1e-9;

/// The robot-side limits every sample is checked against.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveLimits {
    /// mm/s of carriage travel, per leg.
    pub joint_v_max: Option<[f64; 3]>,
    /// mm/s² of carriage travel, per leg.
    pub joint_a_max: Option<[f64; 3]>,
    /// Lowest accepted local condition index (0 = only singular points fail).
    pub min_lci: f64,
    /// `[actuators] force_max_n`: the largest |effort| of one actuator, N.
    pub force_max_n: Option<f64>,
    /// `[actuators] ball_joint_preload_n`: the largest tension a leg's spring-held ball
    /// joints hold, N.
    pub ball_joint_preload_n: Option<f64>,
}

/// What a violation is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ViolationKind {
    Unreachable(OutReason),
    JointSpeed,
    JointAccel,
    LowLci,
    /// The planned axis is faster than the segment's v_max.
    SegmentSpeed,
    SegmentAccel,
    SegmentJerk,
    /// An actuator's |effort| is over `force_max_n` (`leg` is the actuator).
    ActuatorForce,
    /// A leg's tension is over `ball_joint_preload_n`: its ball joints would separate.
    LegTension,
}

impl ViolationKind {
    pub fn name(self) -> &'static str {
        match self {
            ViolationKind::Unreachable(reason) => reason.name(),
            ViolationKind::JointSpeed => "joint_v_max",
            ViolationKind::JointAccel => "joint_a_max",
            ViolationKind::LowLci => "min_lci",
            ViolationKind::SegmentSpeed => "segment_v_max",
            ViolationKind::SegmentAccel => "segment_a_max",
            ViolationKind::SegmentJerk => "segment_j_max",
            ViolationKind::ActuatorForce => "force_max_n",
            ViolationKind::LegTension => "ball_joint_preload_n",
        }
    }

    /// Whether a lower value is farther past the limit (a carriage below stroke_min, a
    /// negative discriminant, a low lci) rather than a higher one (a speed, an angle).
    pub fn lower_is_worse(self) -> bool {
        match self {
            ViolationKind::Unreachable(reason) => !matches!(
                reason,
                OutReason::AboveStroke | OutReason::BallJoint | OutReason::AssemblyMode
            ),
            ViolationKind::LowLci => true,
            ViolationKind::JointSpeed
            | ViolationKind::JointAccel
            | ViolationKind::SegmentSpeed
            | ViolationKind::SegmentAccel
            | ViolationKind::SegmentJerk
            | ViolationKind::ActuatorForce
            | ViolationKind::LegTension => false,
        }
    }

    /// Whether this check is on the dynamics (the forces), not the motion.
    pub fn is_dynamic(self) -> bool {
        matches!(
            self,
            ViolationKind::ActuatorForce | ViolationKind::LegTension
        )
    }

    /// A bit for the per-sample flags column.
    fn bit(self) -> u32 {
        let index = match self {
            ViolationKind::Unreachable(reason) => reason as u32,
            ViolationKind::JointSpeed => 8,
            ViolationKind::JointAccel => 9,
            ViolationKind::LowLci => 10,
            ViolationKind::SegmentSpeed => 11,
            ViolationKind::SegmentAccel => 12,
            ViolationKind::SegmentJerk => 13,
            ViolationKind::ActuatorForce => 14,
            ViolationKind::LegTension => 15,
        };
        1 << index
    }
}

/// One broken check at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    pub t: f64,
    /// 1-based segment number.
    pub segment: usize,
    pub kind: ViolationKind,
    /// 1-based leg, where one is at fault (joint-space axes are legs too).
    pub leg: Option<usize>,
    /// The task-space axis ("x", "y", "z") of a linear move's own limit.
    pub axis: Option<&'static str>,
    pub value: f64,
    pub limit: Option<f64>,
}

/// All violations of one kind on one leg or axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViolationGroup {
    pub first: Violation,
    pub count: usize,
    /// The value farthest past the limit.
    pub worst: f64,
}

/// The outcome of checking every sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Validation {
    /// Broken checks summed over samples.
    pub count: usize,
    pub first: Option<Violation>,
    /// By first occurrence.
    pub groups: Vec<ViolationGroup>,
    /// Per sample: the names of the checks it broke.
    flags: Vec<u32>,
}

impl Validation {
    pub fn is_clean(&self) -> bool {
        self.count == 0
    }

    /// The first broken force or preload check (groups are in order of first occurrence).
    pub fn first_dynamic(&self) -> Option<Violation> {
        self.groups
            .iter()
            .map(|group| group.first)
            .find(|first| first.kind.is_dynamic())
    }

    /// The broken checks of sample `index`, joined by ';' (empty when none).
    pub fn flags_of(&self, index: usize) -> String {
        let bits = self.flags.get(index).copied().unwrap_or(0);
        if bits == 0 {
            return String::new();
        }
        ALL_KINDS
            .iter()
            .filter(|kind| bits & kind.bit() != 0)
            .map(|kind| kind.name())
            .collect::<Vec<_>>()
            .join(";")
    }

    fn record(&mut self, index: usize, violation: Violation) {
        self.count += 1;
        self.flags[index] |= violation.kind.bit();
        if self.first.is_none() {
            self.first = Some(violation);
        }
        let same = |group: &&mut ViolationGroup| {
            group.first.kind == violation.kind
                && group.first.leg == violation.leg
                && group.first.axis == violation.axis
        };
        match self.groups.iter_mut().find(same) {
            Some(group) => {
                group.count += 1;
                let worse = if violation.kind.lower_is_worse() {
                    violation.value < group.worst
                } else {
                    violation.value > group.worst
                };
                if worse {
                    group.worst = violation.value;
                }
            }
            None => self.groups.push(ViolationGroup {
                first: violation,
                count: 1,
                worst: violation.value,
            }),
        }
    }
}

const ALL_KINDS: [ViolationKind; 16] = [
    ViolationKind::Unreachable(OutReason::NoSolution),
    ViolationKind::Unreachable(OutReason::BelowStroke),
    ViolationKind::Unreachable(OutReason::AboveStroke),
    ViolationKind::Unreachable(OutReason::BallJoint),
    ViolationKind::Unreachable(OutReason::AssemblyMode),
    ViolationKind::Unreachable(OutReason::NoForwardKinematics),
    ViolationKind::Unreachable(OutReason::RodPastPerpendicular),
    ViolationKind::Unreachable(OutReason::Type2Singular),
    ViolationKind::JointSpeed,
    ViolationKind::JointAccel,
    ViolationKind::LowLci,
    ViolationKind::SegmentSpeed,
    ViolationKind::SegmentAccel,
    ViolationKind::SegmentJerk,
    ViolationKind::ActuatorForce,
    ViolationKind::LegTension,
];

fn abs3(values: [f64; 3]) -> [f64; 3] {
    values.map(f64::abs)
}

fn exceeds(value: f64, limit: f64) -> bool {
    value > limit * (1.0 + RELATIVE_TOLERANCE) + 1e-12
}

/// Checks every sample of `plan` (the motion only; see [`validate_with_forces`]).
pub fn validate(plan: &Plan, samples: &[TrajSample], limits: &DriveLimits) -> Validation {
    validate_with_forces(plan, samples, &[], limits)
}

/// Checks every sample of `plan`, and `forces[i]` (the inverse dynamics of sample i, where
/// it has one) against the force and preload limits.
pub fn validate_with_forces(
    plan: &Plan,
    samples: &[TrajSample],
    forces: &[Option<Forces>],
    limits: &DriveLimits,
) -> Validation {
    let mut validation = Validation {
        flags: vec![0; samples.len()],
        ..Validation::default()
    };
    for (index, sample) in samples.iter().enumerate() {
        let segment = &plan.segments[sample.segment];
        let base = Violation {
            t: sample.t,
            segment: segment.number,
            kind: ViolationKind::LowLci,
            leg: None,
            axis: None,
            value: 0.0,
            limit: None,
        };
        match sample.reach {
            Reach::Unreachable { leg, reason, value } => {
                let violation = Violation {
                    kind: ViolationKind::Unreachable(reason),
                    leg,
                    value,
                    ..base
                };
                validation.record(index, violation);
            }
            Reach::Reachable { lci } => {
                if lci < limits.min_lci {
                    let violation = Violation {
                        value: lci,
                        limit: Some(limits.min_lci),
                        ..base
                    };
                    validation.record(index, violation);
                }
            }
        }
        let sample_forces = forces.get(index).copied().flatten();
        // Efforts either way along the rail; a leg's force only in tension (positive).
        let efforts = sample_forces.map(|f| f.effort.map(f64::abs));
        let tensions = sample_forces.map(|f| f.leg_force);
        let drive_checks = [
            (
                ViolationKind::JointSpeed,
                limits.joint_v_max,
                sample.qd.map(abs3),
            ),
            (
                ViolationKind::JointAccel,
                limits.joint_a_max,
                sample.qdd.map(abs3),
            ),
            (
                ViolationKind::ActuatorForce,
                limits.force_max_n.map(|f| [f; 3]),
                efforts,
            ),
            (
                ViolationKind::LegTension,
                limits.ball_joint_preload_n.map(|f| [f; 3]),
                tensions,
            ),
        ];
        for (kind, limit, values) in drive_checks {
            let (Some(limit), Some(values)) = (limit, values) else {
                continue;
            };
            for leg in 0..3 {
                if exceeds(values[leg], limit[leg]) {
                    let violation = Violation {
                        kind,
                        leg: Some(leg + 1),
                        value: values[leg],
                        limit: Some(limit[leg]),
                        ..base
                    };
                    validation.record(index, violation);
                }
            }
        }
        let spec = &segment.spec;
        let jerk_limit = match plan.planner {
            Planner::SCurve => spec.j_max,
            // A trapezoid's jerk is an impulse at each phase change; nothing to sample.
            Planner::Seed | Planner::Trapezoid => None,
        };
        let axis_checks = [
            (ViolationKind::SegmentSpeed, Some(spec.v_max), sample.axis_v),
            (ViolationKind::SegmentAccel, Some(spec.a_max), sample.axis_a),
            (ViolationKind::SegmentJerk, jerk_limit, sample.axis_j),
        ];
        for (kind, limit, values) in axis_checks {
            let Some(limit) = limit else {
                continue;
            };
            for axis in 0..3 {
                if exceeds(values[axis].abs(), limit[axis]) {
                    let (leg, axis_name) = match sample.mode {
                        Mode::Linear => (None, Some(Mode::Linear.axis_names()[axis])),
                        Mode::Joint => (Some(axis + 1), None),
                    };
                    let violation = Violation {
                        kind,
                        leg,
                        axis: axis_name,
                        value: values[axis].abs(),
                        limit: Some(limit[axis]),
                        ..base
                    };
                    validation.record(index, violation);
                }
            }
        }
    }
    validation
}
