//! WGSL sources. Shared math lives once in `shaders/kinematics.wgsl` and is composed in
//! front of each kernel, so every kernel evaluates exactly the same contract.

pub const KINEMATICS: &str = include_str!("../../../shaders/kinematics.wgsl");
pub const WORKSPACE: &str = include_str!("../../../shaders/workspace.wgsl");
pub const FORWARD: &str = include_str!("../../../shaders/forward.wgsl");
/// Self-contained (no kinematics): the compute ceiling of `deltaspace bench`.
pub const CEILING: &str = include_str!("../../../shaders/ceiling.wgsl");

/// A kernel's full source: the shared kinematics followed by the kernel.
pub fn compose(kernel: &str) -> String {
    format!("{KINEMATICS}\n{kernel}")
}

/// Every kernel the crate builds, by name, for validation.
pub fn all_kernels() -> Vec<(&'static str, String)> {
    let mut kernels = compute_kernels();
    kernels.push(("render_slice", crate::render::slice_source()));
    kernels.push(("render_view3d", crate::render::view3d_source()));
    kernels
}

/// The compute kernels, which [`super::GpuContext::compute_module`] builds without forced
/// loop bounding: only these sources can reach it, and the test below reviews their loops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ComputeKernel {
    Workspace,
    Sweep,
    Forward,
    Ceiling,
}

impl ComputeKernel {
    pub const ALL: [ComputeKernel; 4] =
        [Self::Workspace, Self::Sweep, Self::Forward, Self::Ceiling];

    pub fn name(self) -> &'static str {
        match self {
            Self::Workspace => "workspace",
            Self::Sweep => "sweep",
            Self::Forward => "forward",
            Self::Ceiling => "ceiling",
        }
    }

    pub fn source(self) -> String {
        match self {
            Self::Workspace => compose(WORKSPACE),
            Self::Sweep => compose(crate::summary_kernel::SOURCE),
            Self::Forward => compose(FORWARD),
            Self::Ceiling => CEILING.to_string(),
        }
    }
}

/// Every compute kernel by name.
pub fn compute_kernels() -> Vec<(&'static str, String)> {
    ComputeKernel::ALL
        .iter()
        .map(|kernel| (kernel.name(), kernel.source()))
        .collect()
}

#[cfg(test)]
mod tests {
    /// Every loop header of the compute kernels, each reviewed to have a constant trip count
    /// (the safety condition of `GpuContext::compute_module`). A new loop fails this test until
    /// it is reviewed and listed here.
    const REVIEWED_LOOPS: &[&str] = &[
        "for (var sweep = 0u; sweep < SVD_SWEEPS; sweep++) {",
        "for (var leg = 0u; leg < 3u; leg++) {",
        "for (var k = 0u; k < 3u; k++) {",
        "for (var row = 0u; row < ROWS_PER_LANE; row++) {",
        "for (var k = 0u; k < TILES_PER_GROUP; k++) {",
        "for (var row = 0u; row < ROWS; row++) {",
        "for (var i = 0u; i < ITERATIONS; i++) {",
    ];

    /// Lines of `source` with a loop that is not a reviewed constant-count `for`.
    fn unreviewed_loops(source: &str) -> Vec<String> {
        source
            .lines()
            .map(|line| line.split("//").next().unwrap_or("").trim())
            .filter(|code| {
                let words: Vec<&str> = code
                    .split(|c: char| !c.is_alphanumeric() && c != '_')
                    .collect();
                let is_loop = ["for", "loop", "while"].iter().any(|k| words.contains(k));
                is_loop && !REVIEWED_LOOPS.contains(code)
            })
            .map(str::to_string)
            .collect()
    }

    #[test]
    fn compute_kernels_have_only_reviewed_constant_loops() {
        for (name, source) in super::compute_kernels() {
            assert_eq!(unreviewed_loops(&source), Vec::<String>::new(), "{name}");
            assert!(
                source.contains("for (var"),
                "{name}: the scan saw no loop at all"
            );
        }
    }

    /// The scan catches an unlisted `for`, a `loop` and a `while`, and ignores comments.
    #[test]
    fn unreviewed_loops_are_found() {
        let source = "for (var k = 0u; k < n; k++) {\n  loop {\n while (x) {\n// loop\n\
                      for (var leg = 0u; leg < 3u; leg++) {";
        assert_eq!(unreviewed_loops(source).len(), 3);
    }
}
