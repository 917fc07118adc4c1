//! The rotary delta's WGSL twin (shaders/kinematics_rotary.wgsl) held to its f64 reference
//! (crates/model/src/rotary*.rs, DESIGN §11), through the test kernel
//! shaders/rotary_probe.wgsl: the evaluation on over a million points of 20 random robots and
//! an IRB-360-sized one (evaluate.rs), FK on joint triples and the legs' box test
//! (forward.rs). Every comparison also runs against a planted wrong reference and is seen to
//! fail. GPU tests run on the adapter WGPU_BACKEND selects (CI: Vulkan lavapipe and GL
//! llvmpipe); without one they are skipped, except under DELTASPACE_REQUIRE_GPU=1.

mod atan2;
mod compare;
mod evaluate;
mod forward;
mod inputs;
pub(crate) mod probe;

use std::sync::OnceLock;

use crate::GpuContext;
use probe::RotaryProbe;

/// The probe on WGPU_BACKEND's adapter, shared by the tests; `None` skips the calling test
/// and reports it (`crate::test_gpu`), except under DELTASPACE_REQUIRE_GPU=1.
#[track_caller]
fn probe() -> Option<&'static RotaryProbe> {
    static PROBE: OnceLock<Result<RotaryProbe, String>> = OnceLock::new();
    let found = PROBE.get_or_init(|| {
        let ctx = GpuContext::new(None).map_err(|err| err.to_string())?;
        eprintln!("GPU adapter: {}", ctx.adapter.label());
        Ok(RotaryProbe::new(ctx))
    });
    crate::test_gpu::or_skip(found.as_ref())
}
