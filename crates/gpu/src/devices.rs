//! The map layer's `Accelerator` and `Device`, on wgpu: one context per opened adapter,
//! shared by the evaluator, the FK kernel, the renderer and the simulation batch made from it.

use deltaspace_map::figures::FigureRenderer;
use deltaspace_map::jointmap::ForwardEvaluator;
use deltaspace_map::simulation::batch::BatchRunner;
use deltaspace_map::{Accelerator, Device, Evaluator, GpuError};

use crate::render::Renderer;
use crate::{GpuBatch, GpuContext, GpuEvaluator, GpuForward};

/// Opens wgpu adapters (`--adapter NAME`, else WGPU_ADAPTER_NAME, WGPU_BACKEND and
/// WGPU_POWER_PREF).
#[derive(Debug, Clone, Copy, Default)]
pub struct Wgpu;

impl Accelerator for Wgpu {
    fn open(&self, adapter: Option<&str>) -> Result<Box<dyn Device>, GpuError> {
        Ok(Box::new(GpuContext::new(adapter)?))
    }
}

impl Device for GpuContext {
    fn label(&self) -> String {
        self.adapter.label()
    }

    fn evaluator(&self) -> Result<Box<dyn Evaluator>, GpuError> {
        Ok(Box::new(GpuEvaluator::new(self.clone())?))
    }

    fn forward(&self) -> Result<Box<dyn ForwardEvaluator>, GpuError> {
        Ok(Box::new(GpuForward::new(self.clone())?))
    }

    fn renderer(&self) -> Result<Box<dyn FigureRenderer>, GpuError> {
        Ok(Box::new(Renderer::on(self.clone())?))
    }

    fn batch(&self) -> Result<Box<dyn BatchRunner>, GpuError> {
        Ok(Box::new(GpuBatch::new(self.clone())?))
    }
}
