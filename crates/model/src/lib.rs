//! deltaspace's model layer (DESIGN §4, layer 1): the robot as a user describes it, its
//! presets and validation, the f64 reference of the evaluation contract (IK, FK, Jacobian
//! metrics), the 3×3 singular values, and the sample grid. No GPU, no command line, no I/O.

mod errors;
mod geometry;
mod grid;
mod kinematics;
mod linalg;

pub use errors::{FkError, GeometryError, GridError, IkError, IkFailure};
pub use geometry::{Architecture, Geometry, Masses, MIN_AZIMUTH_GAP_DEG, PRESET_NAMES};
pub use grid::{
    capsule_box, check_step, default_box, snap_box, snapped_default_box, step_for_samples, BoxMm,
    GridSpec, MAX_LAYER_SAMPLES,
};
pub use kinematics::{
    ball_joint_angle_deg, evaluate, fk, ik, jacobian, leg_root, reason_bit, rod_vector,
    sphere_intersection, Joints, LegRoot, Model, Point, Sample, REASON_ABOVE_STROKE,
    REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT, REASON_BELOW_STROKE, REASON_NO_SOLUTION,
};
pub use linalg::singular_values3;
