//! Where work runs: the `auto | gpu | cpu` choice, and the traits the GPU layer implements so
//! that the map layer can use a device without depending on it.

use crate::figures::FigureRenderer;
use crate::jointmap::ForwardEvaluator;
use crate::{CpuEvaluator, Evaluator, GpuError};

/// Where a map is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The GPU when an adapter exists, else the CPU (and it says so).
    Auto,
    Gpu,
    Cpu,
}

impl Backend {
    pub const ALL: [Backend; 3] = [Backend::Auto, Backend::Gpu, Backend::Cpu];

    /// The name the command line and the files use.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Gpu => "gpu",
            Backend::Cpu => "cpu",
        }
    }

    /// The backend called `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|backend| backend.name() == name)
    }
}

/// Opens devices (deltaspace-gpu implements it with wgpu).
pub trait Accelerator {
    /// The adapter whose name contains `adapter` (case-insensitive), or the environment's
    /// choice when `None`.
    fn open(&self, adapter: Option<&str>) -> Result<Box<dyn Device>, GpuError>;
}

/// One opened device and what it can run.
pub trait Device {
    /// "name (Backend)".
    fn label(&self) -> String;
    /// A map evaluator (WGSL f32).
    fn evaluator(&self) -> Result<Box<dyn Evaluator>, GpuError>;
    /// The joint-space (FK) kernel.
    fn forward(&self) -> Result<Box<dyn ForwardEvaluator>, GpuError>;
    /// The figure renderer.
    fn renderer(&self) -> Result<Box<dyn FigureRenderer>, GpuError>;
}

/// What [`choose`] decided: the evaluator, its device (none on the CPU), and why `auto`
/// fell back to the CPU when it did.
pub struct Chosen {
    pub evaluator: Box<dyn Evaluator>,
    pub device: Option<Box<dyn Device>>,
    /// The GPU error that made `auto` run on the CPU.
    pub fallback: Option<GpuError>,
}

/// The one backend chooser: `cpu` never opens a device; `gpu` requires one; `auto` takes
/// one when it opens and builds its evaluator, else falls back to the CPU and says why.
pub fn choose(
    backend: Backend,
    adapter: Option<&str>,
    accelerator: &dyn Accelerator,
) -> Result<Chosen, GpuError> {
    let cpu = |fallback| Chosen {
        evaluator: Box::new(CpuEvaluator),
        device: None,
        fallback,
    };
    let gpu = || -> Result<Chosen, GpuError> {
        let device = accelerator.open(adapter)?;
        Ok(Chosen {
            evaluator: device.evaluator()?,
            device: Some(device),
            fallback: None,
        })
    };
    match backend {
        Backend::Cpu => Ok(cpu(None)),
        Backend::Gpu => gpu(),
        Backend::Auto => Ok(gpu().unwrap_or_else(|err| cpu(Some(err)))),
    }
}
