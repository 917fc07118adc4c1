//! WGSL sources. Shared math lives once in `shaders/kinematics.wgsl` and is composed in
//! front of each kernel, so every kernel evaluates exactly the same contract.

pub const KINEMATICS: &str = include_str!("../../shaders/kinematics.wgsl");
pub const WORKSPACE: &str = include_str!("../../shaders/workspace.wgsl");
pub const FORWARD: &str = include_str!("../../shaders/forward.wgsl");
/// Self-contained (no kinematics): the compute ceiling of `deltaspace bench`.
pub const CEILING: &str = include_str!("../../shaders/ceiling.wgsl");

/// A kernel's full source: the shared kinematics followed by the kernel.
pub fn compose(kernel: &str) -> String {
    format!("{KINEMATICS}\n{kernel}")
}

/// Every kernel the crate builds, by name, for validation.
pub fn all_kernels() -> Vec<(&'static str, String)> {
    vec![
        ("workspace", compose(WORKSPACE)),
        ("sweep", compose(super::sweep::SOURCE)),
        ("forward", compose(FORWARD)),
        ("ceiling", CEILING.to_string()),
        ("render_slice", crate::render::shaders::slice_source()),
        ("render_view3d", crate::render::shaders::view3d_source()),
    ]
}
