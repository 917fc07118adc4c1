//! deltaspace's model layer (DESIGN §4, layer 1): the robot as a user describes it, its
//! presets and validation, the f64 reference of the evaluation contract (IK, FK, Jacobian
//! metrics), the dynamics (inverse dynamics and its at-rest affine form), the 3×3 singular
//! values, and the sample grid. No GPU, no command line, no I/O.

mod angle;
mod dynamics;
mod errors;
mod excerpt;
mod forward_dynamics;
mod geometry;
mod grid;
mod kinematics;
mod limits;
mod linalg;
mod linear;
mod linear_dynamics;
mod linear_geometry;
mod linear_lanes;
mod presets;
mod robot;
mod robot_masses;
mod rods;
mod rotary;
mod rotary_bounds;
mod rotary_dynamics;
mod rotary_errors;
mod rotary_fk;
mod rotary_geometry;
mod rotary_ik;
mod rotary_metrics;
mod rotary_presets;
mod scan;

pub use angle::angle_upper;
pub use dynamics::{
    inverse_dynamics, rest_affine, rotary_inverse_dynamics, rotary_rest_affine, DynamicsSample,
    Forces, RestAffine,
};
pub use errors::{DynamicsError, FkError, GeometryError, GridError, IkError, IkFailure};
pub use excerpt::{excerpt, toml_message, EXCERPT_CHARS};
pub use forward_dynamics::{equation_of_motion, forward_dynamics, EquationOfMotion};
pub use geometry::{
    check_mass, Architecture, Geometry, MAX_FORCE_N, MAX_LENGTH_MM, MAX_MASS_KG,
    MIN_AZIMUTH_GAP_DEG,
};
pub use grid::{check_step, BoxMm, GridSpec, MAX_LAYER_SAMPLES};
pub use kinematics::{
    box_fails_a_leg, evaluate, evaluate_lanes, evaluate_lanes_in, fk, ik, jacobian,
    sphere_intersection, Model,
};
pub use limits::LIMIT_ROUNDOFF;
pub use linalg::{singular_values3, singular_values3_lanes, RowLanes};
pub use linear::{leg_root, rod_vector, LegRoot};
pub use linear_dynamics::SINGULAR_T1;
pub use linear_geometry::{Actuators, LinearArchitecture, LinearGeometry, Masses};
pub use linear_lanes::ball_joint_angle_deg;
pub use linear_lanes::LaneWork;
pub use presets::{PresetFacts, PRESET_NAMES};
pub use robot::{
    reason_bit, Joints, LaneNeeds, LanePoints, LaneSamples, LinearModel, Point, Sample,
    REASON_ABOVE_STROKE, REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT, REASON_BELOW_STROKE,
    REASON_NO_SOLUTION,
};
pub use robot_masses::{Friction, RobotMasses};
pub use rods::{Bodies, RodModel, State, GRAVITY_MM_S2, MAX_RATE, N_PER_KG_MM_S2, SINGULAR_T2};
pub use rotary::{
    jacobian as rotary_jacobian, leg_root as rotary_leg_root,
    sphere_intersection as rotary_sphere_intersection, ArmAngles, RotaryLegRoot, RotaryModel,
};
pub use rotary_dynamics::{
    shoulder_inertia_kg_mm2 as rotary_shoulder_inertia_kg_mm2, NM_PER_KG_MM2_S2,
};
pub use rotary_errors::{BallJoint, RotaryFkError, RotaryIkError, RotaryIkFailure};
pub use rotary_fk::{fk as rotary_fk, fk_deg as rotary_fk_deg};
pub use rotary_geometry::{
    RotaryActuators, RotaryArchitecture, RotaryGeometry, RotaryMasses, MAX_INERTIA_KGM2,
};
pub use rotary_ik::{ik as rotary_ik, ik_deg as rotary_ik_deg};
pub use rotary_metrics::{
    angle_deg as rotary_ball_joint_angle_deg, evaluate as rotary_evaluate,
    leg_slacks as rotary_leg_slacks, RotaryLegSlacks,
};
pub use rotary_presets::{
    ClaimCoverage, KlipperBound, KlipperRotaryConfig, RotaryClaim,
    IRB360_SHOULDERS_BELOW_BASE_FRAME_MM, IRB360_TCP_BELOW_PIVOTS_MM, IRB360_TCP_FITTED_MM,
    IRB360_ZERO_POSE_Q_DEG, IRB360_ZERO_POSE_Z_MM, KLIPPER_EFFECTOR_RADIUS_MM, ROTARY_PRESET_NAMES,
};
pub use scan::{
    capsule_box, default_box, default_step, design_box, reach_box, snap_box, snapped_default_box,
    step_for_samples, ReachScan, DESIGN_SCAN_CELLS,
};
