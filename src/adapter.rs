//! Adapter selection, for the edges (the CLI, tests, benchmarks, Python). The library
//! itself takes injected kernels ([`crate::kernels::Kernels`]) built on an injected
//! `wgpu::Device`/`Queue`.
//!
//! Honours `WGPU_BACKEND` (e.g. `vulkan`, `gl`) and `WGPU_ADAPTER_NAME` (case-insensitive
//! substring of the adapter name). Without `WGPU_BACKEND` only the primary backends
//! (Vulkan, Metal, DX12) are searched: GL compute is too limited for these kernels.

use crate::gpu::GpuKernels;
use crate::kernels::{BackendInfo, Kernels};

/// Which kind of adapter to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AdapterChoice {
    /// A hardware GPU when present, else the software adapter.
    Auto,
    /// Only a hardware GPU.
    Gpu,
    /// Only the software adapter (Mesa lavapipe).
    Software,
    /// No Vulkan at all: the kernels' CPU twins, on every core the process may use.
    Cpu,
}

impl AdapterChoice {
    /// Refuse `what` (an option needing the raster pipeline, e.g. an oblique view) on the
    /// CPU twins, which have none.
    pub fn check_raster(self, what: &str) -> Result<(), crate::error::Error> {
        if self == AdapterChoice::Cpu {
            return Err(crate::error::Error::Argument(format!(
                "{what} needs a Vulkan adapter (a GPU or the software one); {} has no raster pipeline",
                crate::face::opt_str("adapter", "cpu")
            )));
        }
        Ok(())
    }
}

impl std::str::FromStr for AdapterChoice {
    type Err = String;
    /// `auto`, `gpu`, `software` or `cpu` (as `--adapter` takes them).
    fn from_str(s: &str) -> Result<Self, String> {
        use clap::ValueEnum;
        <Self as ValueEnum>::from_str(s, false).map_err(|_| {
            let names: Vec<String> = Self::value_variants()
                .iter()
                .filter_map(|v| v.to_possible_value())
                .map(|p| p.get_name().to_string())
                .collect();
            format!("adapter {s:?}: allowed {}", names.join(", "))
        })
    }
}

/// Why no adapter could be had.
#[derive(Debug, thiserror::Error)]
pub enum AdapterError {
    /// Nothing matched.
    #[error("no {wanted} adapter found{filter}; install a Vulkan driver for the software adapter (apt-get install mesa-vulkan-drivers), or {} to run the CPU twins", crate::face::cpu_remedy())]
    NotFound {
        /// What was asked for.
        wanted: &'static str,
        /// The WGPU_ADAPTER_NAME and WGPU_BACKEND filters in force, if any.
        filter: String,
    },
    /// The device could not be created.
    #[error("cannot open adapter {name}: {reason}")]
    Device {
        /// Adapter.
        name: String,
        /// wgpu's reason.
        reason: String,
    },
}

/// One adapter as listed by `rutgrid adapters`.
#[derive(Clone, Debug)]
pub struct AdapterEntry {
    /// wgpu's description.
    pub info: wgpu::AdapterInfo,
    /// Whether it is the software rasteriser.
    pub software: bool,
}

fn instance() -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::PRIMARY;
    wgpu::Instance::new(desc.with_env())
}

fn rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

fn name_filter() -> Option<String> {
    std::env::var("WGPU_ADAPTER_NAME")
        .ok()
        .filter(|s| !s.is_empty())
        .map(|s| s.to_lowercase())
}

/// The environment's adapter filters as a refusal names them: " matching
/// WGPU_ADAPTER_NAME=…", " with WGPU_BACKEND=…" (and, when wgpu knows none of its names,
/// the names it knows), or nothing.
fn filters_in_force() -> String {
    let mut out = name_filter()
        .map(|f| format!(" matching WGPU_ADAPTER_NAME={f}"))
        .unwrap_or_default();
    if let Some(b) = std::env::var("WGPU_BACKEND").ok().filter(|s| !s.is_empty()) {
        out.push_str(&format!(" with WGPU_BACKEND={b}"));
        if wgpu::Backends::from_comma_list(&b).is_empty() {
            out.push_str(
                " (no backend of that name; allowed vulkan, metal, dx12, gl, comma-separated)",
            );
        }
    }
    out
}

fn matches(choice: AdapterChoice, info: &wgpu::AdapterInfo) -> bool {
    let software = info.device_type == wgpu::DeviceType::Cpu;
    let by_kind = match choice {
        AdapterChoice::Auto => true,
        AdapterChoice::Gpu => !software,
        AdapterChoice::Software => software,
        AdapterChoice::Cpu => false,
    };
    by_kind && name_filter().is_none_or(|f| info.name.to_lowercase().contains(&f))
}

/// Every adapter the instance sees, best first.
pub fn list() -> Vec<AdapterEntry> {
    let inst = instance();
    let mut v: Vec<AdapterEntry> =
        pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()))
            .into_iter()
            .map(|a| {
                let info = a.get_info();
                AdapterEntry {
                    software: info.device_type == wgpu::DeviceType::Cpu,
                    info,
                }
            })
            .collect();
    v.sort_by_key(|e| rank(e.info.device_type));
    v
}

/// An opened device with its queue and a description for reports.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description.
    pub info: wgpu::AdapterInfo,
}

impl GpuContext {
    /// Description in the form summary.json reports.
    pub fn backend_info(&self) -> BackendInfo {
        BackendInfo {
            name: self.info.name.clone(),
            device_type: format!("{:?}", self.info.device_type),
            backend: format!("{:?}", self.info.backend),
        }
    }

    /// The soil kernels on this device (each compiled on first use).
    pub fn kernels(&self) -> Result<GpuKernels, crate::error::Error> {
        GpuKernels::new(self.device.clone(), self.queue.clone(), self.backend_info())
    }
}

/// Open the best adapter allowed by `choice` (and `WGPU_ADAPTER_NAME`).
pub fn open(choice: AdapterChoice) -> Result<GpuContext, AdapterError> {
    let inst = instance();
    let mut adapters: Vec<wgpu::Adapter> =
        pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()))
            .into_iter()
            .filter(|a| matches(choice, &a.get_info()))
            .collect();
    adapters.sort_by_key(|a| rank(a.get_info().device_type));
    let Some(adapter) = adapters.into_iter().next() else {
        return Err(AdapterError::NotFound {
            wanted: match choice {
                AdapterChoice::Auto => "GPU or software",
                AdapterChoice::Gpu => "hardware GPU",
                AdapterChoice::Software => "software (CPU)",
                AdapterChoice::Cpu => "wgpu (--adapter cpu needs none)",
            },
            filter: filters_in_force(),
        });
    };
    let info = adapter.get_info();
    // On a CPU adapter device memory is host memory: the kernels map the row partials in
    // place instead of copying them to a staging buffer (`GpuKernels`).
    let required_features = if info.device_type == wgpu::DeviceType::Cpu {
        adapter.features() & wgpu::Features::MAPPABLE_PRIMARY_BUFFERS
    } else {
        wgpu::Features::empty()
    };
    let desc = wgpu::DeviceDescriptor {
        label: Some("rutgrid"),
        required_features,
        required_limits: adapter.limits(),
        ..Default::default()
    };
    let (device, queue) =
        pollster::block_on(adapter.request_device(&desc)).map_err(|e| AdapterError::Device {
            name: info.name.clone(),
            reason: e.to_string(),
        })?;
    Ok(GpuContext {
        device,
        queue,
        info,
    })
}

/// The kernels `choice` names: the CPU twins for [`AdapterChoice::Cpu`], else the WGSL
/// kernels compiled on the adapter [`open`] picks.
pub fn open_kernels(choice: AdapterChoice) -> Result<Box<dyn Kernels>, crate::error::Error> {
    if choice == AdapterChoice::Cpu {
        return Ok(Box::new(crate::cpu::CpuKernels::default()));
    }
    let ctx = open(choice).map_err(|e| crate::error::Error::NoAdapter(e.to_string()))?;
    Ok(Box::new(ctx.kernels()?))
}

/// Set this process up for Mesa's software adapter: lavapipe's worker threads
/// ([`LAVAPIPE_THREADS_PER_CORE`]) and its runtime folder ([`quiet_mesa`]). Call it at the
/// start of a program, before any thread is spawned and before an adapter is opened (Mesa
/// reads both when it loads). Returns [`quiet_mesa`]'s folder.
pub fn prepare_mesa() -> Option<std::path::PathBuf> {
    let preset = *PRESET_THREADS.get_or_init(|| std::env::var_os("LP_NUM_THREADS").is_some());
    if !preset && std::env::var_os("LP_NUM_THREADS").is_none() {
        std::env::set_var("LP_NUM_THREADS", lavapipe_threads().to_string());
    }
    quiet_mesa()
}

/// llvmpipe's worker threads per core where `LP_NUM_THREADS` is unset (llvmpipe's own
/// default is one per core; a value the user sets wins over both). Two per core ran the
/// kernels' step faster than one on this project's 2-core machine, alternating processes
/// (docs/performance.md's log, 2026-12-24, seventh session). No result depends on it: each
/// invocation writes its own cells, the row sums are integers and the host adds the
/// partials in a fixed order.
pub const LAVAPIPE_THREADS_PER_CORE: usize = 2;

/// Where this process's `LP_NUM_THREADS` came from, for `rutgrid adapters`.
fn threads_source() -> String {
    let ours = lavapipe_threads().to_string();
    match (PRESET_THREADS.get(), std::env::var("LP_NUM_THREADS")) {
        (Some(false), Ok(v)) if v == ours => {
            format!("rutgrid's default, {LAVAPIPE_THREADS_PER_CORE} per core")
        }
        (_, Err(_)) => "unset: llvmpipe's default, one per core".into(),
        _ => "set before rutgrid started".into(),
    }
}

/// Whether `LP_NUM_THREADS` was set before [`prepare_mesa`] first ran.
static PRESET_THREADS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();

/// The worker threads [`prepare_mesa`] gives lavapipe: [`LAVAPIPE_THREADS_PER_CORE`] per core
/// this process may use.
pub fn lavapipe_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get()) * LAVAPIPE_THREADS_PER_CORE
}

/// Mesa's software driver complains on stderr when XDG_RUNTIME_DIR is unset (as in CI);
/// give it a private directory so a command's output stays clean. Call it at the start of
/// a program, before any thread is spawned. Returns the directory when it made one: the
/// caller removes it when done ([`remove_quiet_dir`]).
pub fn quiet_mesa() -> Option<std::path::PathBuf> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return None;
    }
    let tmp = std::env::temp_dir();
    remove_stale_quiet_dirs(&tmp);
    let dir = tmp.join(format!("{QUIET_DIR_PREFIX}{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
    }
    std::env::set_var("XDG_RUNTIME_DIR", &dir);
    Some(dir)
}

/// The name of a [`quiet_mesa`] folder in the temp directory, before its process id.
const QUIET_DIR_PREFIX: &str = "rutgrid-xdg-";

/// Remove the folders [`quiet_mesa`] made in `tmp` for processes that no longer exist: a run
/// killed by SIGKILL cannot remove its own. Only where `/proc` tells which processes run
/// (Linux); a folder of a live process, or of another user (the sticky temp directory
/// refuses), stays. A process in another PID namespace sharing this temp directory looks
/// dead from here: its (empty) folder would be removed, and Mesa would warn again.
fn remove_stale_quiet_dirs(tmp: &std::path::Path) {
    if !std::path::Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(tmp) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let pid = name
            .to_str()
            .and_then(|n| n.strip_prefix(QUIET_DIR_PREFIX))
            .and_then(|p| p.parse::<u32>().ok());
        if let Some(pid) = pid {
            let alive = std::path::Path::new(&format!("/proc/{pid}")).exists();
            if pid != std::process::id() && !alive {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
}

/// Remove the directory [`quiet_mesa`] made (nothing when it made none).
pub fn remove_quiet_dir(dir: Option<std::path::PathBuf>) {
    if let Some(d) = dir {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// `rutgrid adapters`: one line per adapter present (name, device type, backend, kind),
/// the CPU twin, and which one `choice` would use.
pub fn report(choice: AdapterChoice) -> Result<String, AdapterError> {
    let mut out = String::new();
    let all = list();
    if all.is_empty() {
        out += "no adapters found (install a Vulkan driver: apt-get install mesa-vulkan-drivers; or run the CPU twins with --adapter cpu)\n";
    }
    for a in &all {
        let kind = if a.software { "software" } else { "gpu" };
        let (name, t, b) = (&a.info.name, a.info.device_type, a.info.backend);
        out += &format!(
            "{name:<40} {:<14} {:<8} {kind}\n",
            format!("{t:?}"),
            format!("{b:?}")
        );
    }
    out += &format!("{:<40} {:<14} {:<8} cpu\n", "CPU twin", "Cpu", "rust");
    if all.iter().any(|a| a.software) {
        out += &format!(
            "lavapipe threads: LP_NUM_THREADS={} ({})\n",
            std::env::var("LP_NUM_THREADS").unwrap_or_default(),
            threads_source()
        );
    }
    if choice == AdapterChoice::Cpu {
        out += "would use (Cpu): CPU twin (rust)\n";
    } else {
        let chosen = open(choice)?;
        let i = &chosen.info;
        out += &format!("would use ({choice:?}): {} ({:?})\n", i.name, i.backend);
    }
    Ok(out)
}
