//! A headless wgpu device: no window, no surface. The adapter comes from `--adapter NAME`
//! or the environment (WGPU_BACKEND, WGPU_ADAPTER_NAME, WGPU_POWER_PREF), and the device is
//! created with the adapter's real limits, not wgpu's defaults.

use std::sync::{Arc, Mutex};

use deltaspace_model::Architecture;

use super::map_status::MapStatus;
use super::shaders::ComputeKernel;
use deltaspace_map::GpuError;

/// One adapter as `deltaspace info` lists it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AdapterSummary {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    pub driver: String,
    pub max_storage_buffer_binding_size: u64,
    pub max_buffer_size: u64,
    pub max_compute_workgroups_per_dimension: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub max_compute_workgroup_storage_size: u32,
}

impl AdapterSummary {
    /// Whether the adapter runs on the host's own cores (llvmpipe, lavapipe): its device
    /// memory is host memory and its threads are the host's.
    pub fn is_cpu(&self) -> bool {
        self.device_type == "Cpu"
    }

    /// The f32 lanes of one SIMD vector of a CPU adapter, None for any other. llvmpipe names
    /// its vector width, "llvmpipe (LLVM 15.0.6, 256 bits)": 256 bits by default, 512 with
    /// `LP_NATIVE_VECTOR_WIDTH=512` on an AVX-512 host (PERFORMANCE.md, "512-bit vectors");
    /// a CPU adapter that names no width counts as 256 bits. A workgroup as wide as the
    /// vector keeps every lane busy.
    pub fn simd_lanes(&self) -> Option<u32> {
        if !self.is_cpu() {
            return None;
        }
        let bits = self
            .name
            .strip_suffix(" bits)")
            .and_then(|head| head.rsplit([' ', ',']).next())
            .and_then(|width| width.parse::<u32>().ok());
        Some(match bits {
            Some(bits @ (128 | 256 | 512)) => bits / 32,
            _ => 8,
        })
    }

    /// The invocations of a CPU adapter's workgroups (None for any other): one vector, 8 lanes
    /// or 16; a narrower vector (128 bits, not measured) gets two of 4, as before the shapes
    /// followed the width.
    pub fn workgroup_lanes(&self) -> Option<u32> {
        self.simd_lanes()
            .map(|lanes| if lanes >= 16 { 16 } else { 8 })
    }

    /// Whether the host CPU has AVX-512F, where `LP_NATIVE_VECTOR_WIDTH=512` gives llvmpipe
    /// 16-lane vectors.
    pub fn host_has_avx512() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx512f")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    fn new(adapter: &wgpu::Adapter) -> Self {
        let info = adapter.get_info();
        let limits = adapter.limits();
        AdapterSummary {
            name: info.name,
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_string(),
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            max_compute_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
            max_compute_workgroup_storage_size: limits.max_compute_workgroup_storage_size,
        }
    }

    /// "name (Backend)", the adapter label used in summaries.
    pub fn label(&self) -> String {
        format!("{} ({})", self.name, self.backend)
    }
}

fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// The backends WGPU_BACKEND names (all when it is unset). wgpu itself skips a name it does
/// not know, and searches nothing when it is set but empty; here both are an error naming
/// the variable.
pub fn env_backends() -> Result<wgpu::Backends, GpuError> {
    let Ok(value) = std::env::var("WGPU_BACKEND") else {
        return Ok(wgpu::Backends::all());
    };
    const NAMES: [&str; 10] = [
        "vulkan", "vk", "gl", "gles", "opengl", "metal", "mtl", "dx12", "d3d12", "webgpu",
    ];
    let known = value
        .to_lowercase()
        .split(',')
        .all(|name| NAMES.contains(&name.trim()));
    if !known {
        return Err(GpuError::BadEnvironment {
            variable: "WGPU_BACKEND",
            value: deltaspace_model::excerpt(&value, deltaspace_model::EXCERPT_CHARS),
            accepted: "a comma-separated list of vulkan, gl, metal, dx12 (aliases vk, gles, \
                       opengl, mtl, d3d12), or the variable unset for all",
        });
    }
    Ok(wgpu::Backends::from_comma_list(&value))
}

fn adapters(instance: &wgpu::Instance) -> Result<Vec<wgpu::Adapter>, GpuError> {
    Ok(pollster::block_on(
        instance.enumerate_adapters(env_backends()?),
    ))
}

/// Every adapter of the backends WGPU_BACKEND allows (all when unset).
pub fn list_adapters() -> Result<Vec<AdapterSummary>, GpuError> {
    Ok(adapters(&instance())?
        .iter()
        .map(AdapterSummary::new)
        .collect())
}

/// Whether the adapter labelled `label` ("name (Backend)") is the one `wanted` names: its
/// label contains `wanted`, case-insensitive, so `gl` and `vulkan` pick a backend.
fn label_matches(label: &str, wanted: &str) -> bool {
    label.to_lowercase().contains(&wanted.to_lowercase())
}

/// A device and queue with the adapter they came from. Clones share the device.
#[derive(Clone)]
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter: AdapterSummary,
    pub limits: wgpu::Limits,
    /// Whether a storage buffer may also be mapped for reading (`MAPPABLE_PRIMARY_BUFFERS`),
    /// asked for on a CPU adapter only (llvmpipe's lavapipe), whose device memory is host
    /// memory: a kernel's output is then read where the kernel wrote it, without a copy
    /// into a staging buffer. On a discrete GPU mapped device memory is slow to read.
    pub mappable_storage: bool,
    /// Whether shaders may use 64-bit integers (`SHADER_INT64`, asked for wherever the
    /// adapter has it): the records kernel then writes a pair of samples' words in one
    /// store (`ComputeKernel::RecordsWide`), which on llvmpipe halves its stores' loops
    /// over the SIMD lanes.
    pub int64: bool,
    /// The first fault the device reported: lost, or an uncaptured (validation or
    /// out-of-memory) error.
    fault: Arc<Mutex<Option<GpuError>>>,
}

impl GpuContext {
    /// Opens the adapter whose label ("name (Backend)") contains `name` (case-insensitive),
    /// else WGPU_ADAPTER_NAME's, else wgpu's default choice for WGPU_POWER_PREF. A named
    /// adapter that is not there is [`GpuError::NoNamedAdapter`]. Never panics.
    pub fn new(name: Option<&str>) -> Result<Self, GpuError> {
        let instance = instance();
        let adapters = adapters(&instance)?;
        let wanted = match name {
            Some(name) => Some(("--adapter", name.to_string())),
            None => std::env::var("WGPU_ADAPTER_NAME")
                .ok()
                .map(|name| ("WGPU_ADAPTER_NAME", name)),
        }
        .filter(|(_, wanted)| !wanted.is_empty());
        let labels: Vec<String> = adapters
            .iter()
            .map(|adapter| AdapterSummary::new(adapter).label())
            .collect();
        let available = if labels.is_empty() {
            "none".to_string()
        } else {
            labels.join(", ")
        };
        let adapter = match wanted {
            Some((source_name, wanted)) => labels
                .iter()
                .position(|label| label_matches(label, &wanted))
                .map(|index| adapters[index].clone())
                .ok_or_else(|| GpuError::NoNamedAdapter {
                    source_name,
                    wanted: deltaspace_model::excerpt(&wanted, deltaspace_model::EXCERPT_CHARS),
                    available,
                })?,
            None => pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
                force_fallback_adapter: false,
                compatible_surface: None,
                ..Default::default()
            }))
            .map_err(|_| GpuError::NoAdapter {
                requested: String::new(),
                available,
            })?,
        };
        Self::open(&adapter)
    }

    /// Opens every adapter WGPU_BACKEND allows, one context each (`deltaspace bench`).
    pub fn all() -> Result<Vec<Result<Self, GpuError>>, GpuError> {
        Ok(adapters(&instance())?.iter().map(Self::open).collect())
    }

    fn open(adapter: &wgpu::Adapter) -> Result<Self, GpuError> {
        let summary = AdapterSummary::new(adapter);
        let limits = adapter.limits();
        let mappable = wgpu::Features::MAPPABLE_PRIMARY_BUFFERS;
        let int64 = wgpu::Features::SHADER_INT64;
        let features = if summary.is_cpu() {
            adapter.features() & (mappable | int64)
        } else {
            adapter.features() & int64
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("deltaspace"),
            required_features: features,
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|err| GpuError::RequestDevice {
            adapter: summary.label(),
            message: err.to_string(),
        })?;
        let fault = Arc::new(Mutex::new(None));
        let lost_slot = Arc::clone(&fault);
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut slot) = lost_slot.lock() {
                slot.get_or_insert(GpuError::DeviceLost {
                    message: format!("{reason:?}: {message}"),
                });
            }
        });
        let error_slot = Arc::clone(&fault);
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            if let Ok(mut slot) = error_slot.lock() {
                slot.get_or_insert_with(|| GpuError::Rejected {
                    message: error.to_string(),
                });
            }
        }));
        Ok(GpuContext {
            device,
            queue,
            adapter: summary,
            limits,
            mappable_storage: features.contains(mappable),
            int64: features.contains(int64),
            fault,
        })
    }

    /// One of the crate's compute kernels as a shader module, with wgpu's runtime checks
    /// except forced loop bounding. Naga bounds every loop with an extra counter on backends
    /// that need it for safety against infinite loops (Vulkan among them); on lavapipe that
    /// counter alone cost 40 % of the summary map's time (PERFORMANCE.md). Buffer bounds
    /// checks stay on. Only the sources of [`ComputeKernel`] can come here.
    pub(crate) fn compute_module(
        &self,
        kernel: ComputeKernel,
        architecture: Architecture,
    ) -> wgpu::ShaderModule {
        let mut checks = wgpu::ShaderRuntimeChecks::checked();
        checks.force_loop_bounding = false;
        let desc = wgpu::ShaderModuleDescriptor {
            label: Some(kernel.name()),
            source: wgpu::ShaderSource::Wgsl(kernel.source(architecture).into()),
        };
        // SAFETY: `create_shader_module_trusted` requires that, with loop bounding off, no
        // loop of the shader can run forever. The source is one of the crate's compute
        // kernels (map_records, map_summary, joint_forward, ceiling.wgsl and simulate.wgsl
        // with the parts they import), and every loop in them runs at most a constant number
        // of times: the three legs and axes, the eight corners of the rotary delta's
        // `box_fails_leg`, SVD_SWEEPS, ROWS_PER_LANE and ROWS (at most 32,
        // asserted by the hosts), TILES_PER_GROUP (at most 32), the three neighbours of
        // `nearest_axis_index`, the ceiling's ITERATIONS and the simulation's CHUNK_STEPS;
        // the loops over set bits of a mask break early within those
        // counts. The unit test in src/shaders/tests.rs fails on any loop header that is not in
        // its reviewed list.
        unsafe { self.device.create_shader_module_trusted(desc, checks) }
    }

    /// A compute pipeline of `kernel`'s `main`, with `constants` for its pipeline-overridable
    /// constants (the variants and workgroup shapes of one kernel), in `layout` (`None`: the
    /// layout wgpu derives from the shader).
    pub(crate) fn compute_pipeline(
        &self,
        kernel: ComputeKernel,
        architecture: Architecture,
        label: &str,
        layout: Option<&wgpu::PipelineLayout>,
        constants: &[(&str, f64)],
    ) -> wgpu::ComputePipeline {
        let module = self.compute_module(kernel, architecture);
        self.device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout,
                module: &module,
                entry_point: Some("main"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants,
                    ..Default::default()
                },
                cache: None,
            })
    }

    /// Fails if the device was lost or raised an uncaptured error since it was made.
    pub fn check(&self) -> Result<(), GpuError> {
        match self.fault.lock().ok().and_then(|slot| slot.clone()) {
            Some(fault) => Err(fault),
            None => Ok(()),
        }
    }

    /// Waits for all submitted work.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|err| GpuError::DeviceLost {
                message: err.to_string(),
            })?;
        self.check()
    }

    /// Copies the first `size` bytes of `source` back to the host and hands them to `take`.
    pub fn read_buffer<R>(
        &self,
        source: &wgpu::Buffer,
        staging: &wgpu::Buffer,
        size: u64,
        take: impl FnOnce(&[u8]) -> R,
    ) -> Result<R, GpuError> {
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        encoder.copy_buffer_to_buffer(source, 0, staging, 0, size);
        let submission = self.queue.submit([encoder.finish()]);
        let pending = PendingRead::new(staging, size, submission);
        self.finish_read(pending, take)
    }

    /// Waits for `pending`'s submission, hands the mapped bytes to `take` and unmaps.
    pub fn finish_read<R>(
        &self,
        mut pending: PendingRead,
        take: impl FnOnce(&[u8]) -> R,
    ) -> Result<R, GpuError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(pending.submission.clone()),
                timeout: None,
            })
            .map_err(|err| GpuError::DeviceLost {
                message: err.to_string(),
            })?;
        self.check()?;
        // From here this function unmaps on every path that mapped; Drop stays out of it.
        pending.finished = true;
        match pending.status.take_after_poll() {
            Some(Ok(())) => {}
            Some(Err(err)) => {
                return Err(GpuError::Readback {
                    message: err.to_string(),
                })
            }
            None => {
                // Still pending: unmap aborts the request.
                pending.staging.unmap();
                return Err(GpuError::Readback {
                    message: "the map callback never ran".into(),
                });
            }
        }
        let slice = pending.staging.slice(0..pending.size);
        let result = match slice.get_mapped_range() {
            Ok(view) => Ok(take(&view)),
            Err(err) => Err(GpuError::Readback {
                message: err.to_string(),
            }),
        };
        pending.staging.unmap();
        result
    }
}

/// Pipelines compiled on first use, one per architecture (and variant) a kernel has met.
pub struct Pipelines<K> {
    built: Vec<(K, wgpu::ComputePipeline)>,
}

impl<K: PartialEq + Copy> Pipelines<K> {
    pub fn new() -> Self {
        Pipelines { built: Vec::new() }
    }

    /// The pipeline for `key`, built by `build` the first time.
    pub fn get(
        &mut self,
        key: K,
        build: impl FnOnce() -> wgpu::ComputePipeline,
    ) -> &wgpu::ComputePipeline {
        let at = match self.built.iter().position(|(k, _)| *k == key) {
            Some(at) => at,
            None => {
                self.built.push((key, build()));
                self.built.len() - 1
            }
        };
        &self.built[at].1
    }
}

/// A staging buffer being mapped for reading once the submission that copies into it is done:
/// the host can queue more work (the next slab) before it waits with
/// [`GpuContext::finish_read`].
pub struct PendingRead {
    staging: wgpu::Buffer,
    size: u64,
    submission: wgpu::SubmissionIndex,
    status: MapStatus,
    /// Handed to `finish_read`, which unmaps; otherwise Drop unmaps (an error elsewhere
    /// abandoned this read), so that the staging buffer can be used again.
    finished: bool,
}

impl Drop for PendingRead {
    fn drop(&mut self) {
        if !self.finished && !self.status.failed() {
            // Pending: unmap aborts the request; mapped: it releases the mapping.
            self.staging.unmap();
        }
    }
}

impl PendingRead {
    /// Requests the map of `staging[..size]`; `submission` must hold the copy into it.
    pub fn new(staging: &wgpu::Buffer, size: u64, submission: wgpu::SubmissionIndex) -> Self {
        let status = MapStatus::request(staging.slice(0..size));
        PendingRead {
            staging: staging.clone(),
            size,
            submission,
            status,
            finished: false,
        }
    }
}

/// A compute bind group layout whose binding `i` is a buffer of type `types[i]`.
pub fn bind_group_layout(
    device: &wgpu::Device,
    label: &str,
    types: &[wgpu::BufferBindingType],
) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = types
        .iter()
        .enumerate()
        .map(|(binding, &ty)| wgpu::BindGroupLayoutEntry {
            binding: binding as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
}

/// A bind group whose binding `i` is `resources[i]` (every kernel and figure shader here binds
/// its resources in order).
pub fn bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: &[wgpu::BindingResource],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .iter()
        .enumerate()
        .map(|(binding, resource)| wgpu::BindGroupEntry {
            binding: binding as u32,
            resource: resource.clone(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// A bind group whose binding `i` is the whole of `buffers[i]`, as the compute kernels bind.
pub fn buffer_bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let resources: Vec<wgpu::BindingResource> = buffers
        .iter()
        .map(|buffer| buffer.as_entire_binding())
        .collect();
    bind_group(device, label, layout, &resources)
}

/// The pipeline layout of a kernel with the one bind group `layout` (every compute kernel
/// here binds group 0 only).
pub fn pipeline_layout(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    })
}

/// Read-write storage that the host clears or fills (COPY_DST) and copies out (COPY_SRC).
pub const STORAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
    .union(wgpu::BufferUsages::COPY_SRC)
    .union(wgpu::BufferUsages::COPY_DST);
/// A storage buffer the host reads in place ([`GpuContext::mappable_storage`]).
pub const MAPPED_STORAGE: wgpu::BufferUsages =
    wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::MAP_READ);
/// A host-readable copy of a storage buffer.
pub const STAGING: wgpu::BufferUsages =
    wgpu::BufferUsages::MAP_READ.union(wgpu::BufferUsages::COPY_DST);
/// Parameters the host writes before each dispatch.
pub const UNIFORM: wgpu::BufferUsages =
    wgpu::BufferUsages::UNIFORM.union(wgpu::BufferUsages::COPY_DST);

/// A kernel buffer of at least `size` bytes: never under 64, so that an empty grid or slab
/// still binds a valid buffer, and a whole number of 4-byte words, as copies and clears need.
pub fn buffer(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(64).next_multiple_of(4),
        usage,
        mapped_at_creation: false,
    })
}

/// A [`UNIFORM`] buffer for one `T`, a parameter block the host writes before each dispatch.
pub fn uniform_for<T>(device: &wgpu::Device, label: &str) -> wgpu::Buffer {
    buffer(device, label, size_of::<T>() as u64, UNIFORM)
}

/// Records one compute pass into `encoder`: `pipeline` with bind group 0 over `workgroups`.
pub fn compute_pass(
    encoder: &mut wgpu::CommandEncoder,
    label: Option<&str>,
    pipeline: &wgpu::ComputePipeline,
    bind_group: &wgpu::BindGroup,
    (x, y, z): (u32, u32, u32),
) {
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label,
        timestamp_writes: None,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[]);
    pass.dispatch_workgroups(x, y, z);
}

#[cfg(test)]
impl AdapterSummary {
    /// An adapter of this name and type with no limits, for tests of what the name decides.
    pub(crate) fn named(name: &str, device_type: &str) -> Self {
        AdapterSummary {
            name: name.into(),
            backend: "Vulkan".into(),
            device_type: device_type.into(),
            driver: String::new(),
            max_storage_buffer_binding_size: 0,
            max_buffer_size: 0,
            max_compute_workgroups_per_dimension: 0,
            max_compute_invocations_per_workgroup: 0,
            max_compute_workgroup_storage_size: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::AdapterSummary;

    #[test]
    fn simd_lanes_come_from_llvmpipes_name() {
        let lanes = |name: &str| AdapterSummary::named(name, "Cpu").simd_lanes();
        assert_eq!(lanes("llvmpipe (LLVM 15.0.6, 256 bits)"), Some(8));
        assert_eq!(lanes("llvmpipe (LLVM 15.0.6, 512 bits)"), Some(16));
        assert_eq!(lanes("llvmpipe (LLVM 17.0.1, 128 bits)"), Some(4));
        // A CPU adapter that names no width, or one llvmpipe never has, counts as 256 bits.
        assert_eq!(lanes("SwiftShader Device (Subzero)"), Some(8));
        assert_eq!(lanes("llvmpipe (LLVM 15.0.6, 384 bits)"), Some(8));
        assert_eq!(lanes("llvmpipe (LLVM 15.0.6, bits)"), Some(8));
        // A GPU has no SIMD width here, whatever its name says.
        let gpu = AdapterSummary::named("NVIDIA H100 (512 bits)", "DiscreteGpu");
        assert_eq!(gpu.simd_lanes(), None);
    }

    /// Threads sharing one device read buffers back at once, each its own buffers: every read
    /// sees its own callback's outcome and its own bytes, though another thread's poll may
    /// run that callback (`crate::map_status`; before `MapStatus` waited for it, such reads
    /// failed now and then with "the map callback never ran": 4 runs of 6 with the wait set
    /// to zero).
    #[test]
    fn reads_on_a_shared_device_see_their_callbacks() {
        let Some(ctx) = crate::test_gpu::or_skip(super::GpuContext::new(None)) else {
            return;
        };
        std::thread::scope(|scope| {
            for thread in 0..4u32 {
                let ctx = ctx.clone();
                scope.spawn(move || {
                    let source = super::buffer(&ctx.device, "source", 256, super::STORAGE);
                    let staging = super::buffer(&ctx.device, "staging", 256, super::STAGING);
                    for round in 0..300u32 {
                        let word = thread << 16 | round;
                        ctx.queue
                            .write_buffer(&source, 0, &[word.to_le_bytes(); 64].concat());
                        let read = ctx.read_buffer(&source, &staging, 256, |bytes| {
                            u32::from_le_bytes(bytes[252..].try_into().unwrap())
                        });
                        assert_eq!(read, Ok(word), "thread {thread}, round {round}");
                    }
                });
            }
        });
    }
}
