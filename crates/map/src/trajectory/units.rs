//! The words and units of a trajectory's joint space: carriage travel in mm on a linear
//! delta, arm angles in degrees on a rotary one (DESIGN §7), and the actuators' efforts in N
//! or N·m. The CSV columns, the report, the summary and the figures take them from here.

use deltaspace_model::Architecture;

/// A trajectory's joint-space words for one architecture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JointUnits {
    /// The joint value's unit: "mm" or "deg".
    pub q: &'static str,
    pub speed: &'static str,
    pub accel: &'static str,
    /// What a joint value is: "carriage travel" or "arm angle".
    pub what: &'static str,
    /// The actuated body, for plot captions: "carriage" or "arm".
    pub body: &'static str,
    /// The effort's unit and its columns ([`super::samples_csv`]).
    pub effort: &'static str,
    pub effort_columns: [&'static str; 3],
    /// The samples.csv columns of the joint values, rates and accelerations.
    pub q_columns: [&'static str; 9],
}

pub const fn joint_units(architecture: Architecture) -> JointUnits {
    match architecture {
        Architecture::LinearDelta => JointUnits {
            q: "mm",
            speed: "mm/s",
            accel: "mm/s²",
            what: "carriage travel",
            body: "carriage",
            effort: "N",
            effort_columns: ["F1", "F2", "F3"],
            q_columns: [
                "q1_mm",
                "q2_mm",
                "q3_mm",
                "qd1_mm_s",
                "qd2_mm_s",
                "qd3_mm_s",
                "qdd1_mm_s2",
                "qdd2_mm_s2",
                "qdd3_mm_s2",
            ],
        },
        Architecture::RotaryDelta => JointUnits {
            q: "deg",
            speed: "deg/s",
            accel: "deg/s²",
            what: "arm angle",
            body: "arm",
            effort: "N·m",
            effort_columns: ["T1", "T2", "T3"],
            q_columns: [
                "q1_deg",
                "q2_deg",
                "q3_deg",
                "qd1_deg_s",
                "qd2_deg_s",
                "qd3_deg_s",
                "qdd1_deg_s2",
                "qdd2_deg_s2",
                "qdd3_deg_s2",
            ],
        },
    }
}
