//! Where work runs: the `auto | gpu | cpu` choice, and the traits the GPU layer implements so
//! that the map layer can use a device without depending on it.

use crate::figures::FigureRenderer;
use crate::jointmap::ForwardEvaluator;
use crate::simulation::batch::{BatchRunner, CpuBatch};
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
    /// The closed-loop simulation batch runner (`simulate --batch`, WGSL f32).
    fn batch(&self) -> Result<Box<dyn BatchRunner>, GpuError>;
}

/// What [`choose`] decided: a device, or the CPU (with why, when `auto` fell back to it).
pub struct Chosen {
    /// None: the f64 CPU reference.
    pub device: Option<Box<dyn Device>>,
    /// The GPU error that made `auto` run on the CPU.
    pub fallback: Option<GpuError>,
}

impl Chosen {
    /// The evaluator of the choice: the device's, or the f64 CPU reference.
    pub fn evaluator(&self) -> Result<Box<dyn Evaluator>, GpuError> {
        match &self.device {
            Some(device) => device.evaluator(),
            None => Ok(Box::new(CpuEvaluator)),
        }
    }

    /// The simulation batch runner of the choice: the device's, or the f64 loop over rayon.
    pub fn batch(&self) -> Result<Box<dyn BatchRunner>, GpuError> {
        match &self.device {
            Some(device) => device.batch(),
            None => Ok(Box::new(CpuBatch)),
        }
    }

    /// The device of a `gpu` choice (which has one by construction).
    pub fn gpu(&self) -> Result<&dyn Device, GpuError> {
        self.device.as_deref().ok_or_else(|| GpuError::NoAdapter {
            requested: String::new(),
            available: "none (the CPU backend was chosen)".into(),
        })
    }
}

/// The one backend chooser: `cpu` opens no device; `gpu` requires one; `auto` takes one
/// when it opens, else falls back to the CPU and says why, unless the user asked for what
/// is missing (an adapter by name, a WGPU_BACKEND value): that is an error on any backend
/// that opens a device.
pub fn choose(
    backend: Backend,
    adapter: Option<&str>,
    accelerator: &dyn Accelerator,
) -> Result<Chosen, GpuError> {
    let chosen = |device, fallback| Chosen { device, fallback };
    match backend {
        Backend::Cpu => Ok(chosen(None, None)),
        Backend::Gpu => Ok(chosen(Some(accelerator.open(adapter)?), None)),
        Backend::Auto => Ok(match accelerator.open(adapter) {
            Ok(device) => chosen(Some(device), None),
            Err(err) if err.is_unmet_request() => return Err(err),
            Err(err) => chosen(None, Some(err)),
        }),
    }
}
