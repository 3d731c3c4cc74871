//! Headless device creation. Only the CLI, the [`crate::Renderer`] and the tests create
//! devices; everything else takes `&Device, &Queue` from its caller.

use std::sync::{Arc, Mutex};

use crate::error::{Error, Result};

/// A device and queue with the adapter they came from.
pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// Errors no error scope caught, and device loss, as reported by the device's callbacks.
    pub faults: GpuFaults,
}

/// Where a device's uncaptured errors and its loss are recorded, instead of wgpu's default
/// handler (which panics). [`GpuContext::new`] installs it; [`crate::Renderer`] checks it
/// before and after every render and turns a recorded fault into [`Error::Gpu`].
#[derive(Clone, Debug, Default)]
pub struct GpuFaults {
    first: Arc<Mutex<Option<String>>>,
    lost: Arc<Mutex<Option<String>>>,
}

impl GpuFaults {
    /// Installs the handlers on `device`.
    pub fn install(device: &wgpu::Device) -> GpuFaults {
        let f = GpuFaults::default();
        let first = f.first.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            log::error!("uncaptured GPU error: {e}");
            let mut slot = first.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| e.to_string());
        }));
        let lost = f.lost.clone();
        device.set_device_lost_callback(move |reason, msg| {
            log::error!("GPU device lost ({reason:?}): {msg}");
            let mut slot = lost.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| format!("the device was lost ({reason:?}): {msg}"));
        });
        f
    }

    /// Records a fault by hand (for tests, and for embedders that detect one themselves).
    pub fn report(&self, message: impl Into<String>) {
        let mut slot = self.first.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert_with(|| message.into());
    }

    /// Takes the first uncaptured error recorded since the last call, as [`Error::Gpu`]. A
    /// lost device stays lost: that error is returned on every call.
    pub fn check(&self) -> Result<()> {
        if let Some(m) = self.lost.lock().unwrap_or_else(|p| p.into_inner()).as_ref() {
            return Err(Error::Gpu(m.clone()));
        }
        match self.first.lock().unwrap_or_else(|p| p.into_inner()).take() {
            Some(m) => Err(Error::Gpu(format!(
                "uncaptured error from an earlier GPU operation: {m}"
            ))),
            None => Ok(()),
        }
    }
}

/// Optional features tuvcast uses where the adapter has them: f64 methods, GPU timestamps
/// and subgroup operations.
pub fn wanted_features() -> wgpu::Features {
    wgpu::Features::SHADER_F64 | wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::SUBGROUP
}

/// The limits tuvcast asks for: WebGPU defaults, raised to the adapter's own maxima where a
/// scene or image may need more (buffer and binding sizes, texture size, workgroups).
pub fn wanted_limits(adapter: &wgpu::Limits) -> wgpu::Limits {
    wgpu::Limits {
        max_storage_buffer_binding_size: adapter.max_storage_buffer_binding_size,
        max_buffer_size: adapter.max_buffer_size,
        max_texture_dimension_2d: adapter.max_texture_dimension_2d,
        max_storage_buffers_per_shader_stage: adapter.max_storage_buffers_per_shader_stage,
        max_compute_workgroups_per_dimension: adapter.max_compute_workgroups_per_dimension,
        ..wgpu::Limits::default()
    }
}

impl GpuContext {
    /// Picks an adapter with `wgpu::util::initialize_adapter_from_env_or_default`, so that
    /// `WGPU_BACKEND`, `WGPU_ADAPTER_NAME` and `WGPU_POWER_PREF` work, with no surface.
    pub fn new() -> Result<GpuContext> {
        pollster::block_on(Self::new_async())
    }

    /// Like [`GpuContext::new`], but asks for the limits `limits` returns from the adapter's
    /// (for example lower ones, to test what happens at a device's limits).
    pub fn with_limits(limits: impl FnOnce(&wgpu::Limits) -> wgpu::Limits) -> Result<GpuContext> {
        pollster::block_on(Self::with_limits_async(limits))
    }

    pub async fn new_async() -> Result<GpuContext> {
        Self::with_limits_async(wanted_limits).await
    }

    pub async fn with_limits_async(
        limits: impl FnOnce(&wgpu::Limits) -> wgpu::Limits,
    ) -> Result<GpuContext> {
        Self::with_request_async(limits, |_, _| {}).await
    }

    /// Like [`GpuContext::new`], with the device request then adjusted by `adjust`, which sees
    /// the adapter: for a caller that needs more than tuvcast asks for (the ray-query bench
    /// adds experimental features and takes the adapter's full limits).
    pub fn with_request(
        adjust: impl FnOnce(&wgpu::Adapter, &mut wgpu::DeviceDescriptor<'static>),
    ) -> Result<GpuContext> {
        pollster::block_on(Self::with_request_async(wanted_limits, adjust))
    }

    async fn with_request_async(
        limits: impl FnOnce(&wgpu::Limits) -> wgpu::Limits,
        adjust: impl FnOnce(&wgpu::Adapter, &mut wgpu::DeviceDescriptor<'static>),
    ) -> Result<GpuContext> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        // Vulkan/Metal/DX12 unless WGPU_BACKEND says otherwise: probing GL on a headless
        // machine only prints EGL errors.
        desc.backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
        let instance = wgpu::Instance::new(desc);
        check_adapter_name(&instance).await?;
        let adapter = wgpu::util::initialize_adapter_from_env_or_default(&instance, None)
            .await
            .map_err(|e| {
                let hint = match std::env::var("WGPU_ADAPTER_NAME") {
                    Ok(n) => format!("{e}; WGPU_ADAPTER_NAME={n}"),
                    Err(_) => e.to_string(),
                };
                Error::NoAdapter(hint)
            })?;
        let features = adapter.features() & wanted_features();
        let limits = limits(&adapter.limits());
        let mut request = wgpu::DeviceDescriptor {
            label: Some("tuvcast"),
            required_features: features,
            required_limits: limits,
            ..Default::default()
        };
        adjust(&adapter, &mut request);
        let (device, queue) = adapter
            .request_device(&request)
            .await
            .map_err(|e| Error::RequestDevice(e.to_string()))?;
        let faults = GpuFaults::install(&device);
        Ok(GpuContext {
            adapter,
            device,
            queue,
            faults,
        })
    }

    /// "name (backend, driver info)", for reports.
    pub fn adapter_name(&self) -> String {
        adapter_description(&self.adapter)
    }
}

/// A one-line description of an adapter.
pub fn adapter_description(adapter: &wgpu::Adapter) -> String {
    let i = adapter.get_info();
    let driver = if i.driver_info.is_empty() {
        i.driver.clone()
    } else {
        format!("{} {}", i.driver, i.driver_info)
    };
    format!("{} ({:?}, {})", i.name, i.backend, driver.trim())
}

/// wgpu's `initialize_adapter_from_env` panics where `WGPU_ADAPTER_NAME` matches no adapter;
/// this is its test (the lowercased name contains the lowercased variable, over every backend)
/// made first, so that case is an error naming the adapters there are.
async fn check_adapter_name(instance: &wgpu::Instance) -> Result<()> {
    let Ok(want) = std::env::var("WGPU_ADAPTER_NAME") else {
        return Ok(());
    };
    let names: Vec<String> = (instance.enumerate_adapters(wgpu::Backends::all()).await)
        .iter()
        .map(|a| a.get_info().name)
        .collect();
    if names
        .iter()
        .any(|n| n.to_lowercase().contains(&want.to_lowercase()))
    {
        return Ok(());
    }
    let have = if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    };
    Err(Error::NoAdapter(format!(
        "WGPU_ADAPTER_NAME={want} matches no adapter (adapters found: {have})"
    )))
}
