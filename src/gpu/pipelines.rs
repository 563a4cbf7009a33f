//! The compute pipelines, specialised by the scene's features (override constants), each
//! with its explicit bind-group layout, each compiled when a pass first records it.

use std::sync::OnceLock;

use super::*;

/// A compute pipeline with its explicit bind-group layout. The layout is made at once (bind
/// groups are built on it before any dispatch); the pipeline is compiled on the first
/// [`Pipe::pipeline`] call: compiling is most of what opening the kernels costs on the
/// software adapter, and a run records only some of them (no flow kernels without soil
/// flow, no reduction kernels where the host sums the partials, the contact variants its
/// steps use).
pub(super) struct Pipe {
    pipeline: OnceLock<wgpu::ComputePipeline>,
    pub(super) layout: wgpu::BindGroupLayout,
    pub(super) bindings: &'static [bind::Binding],
    device: wgpu::Device,
    name: &'static str,
    entry: &'static str,
    constants: Vec<(&'static str, f64)>,
}

impl Pipe {
    /// The pipeline, compiled on first use.
    pub(super) fn pipeline(&self) -> &wgpu::ComputePipeline {
        self.pipeline.get_or_init(|| {
            let k = shaders::kernel(self.name);
            let module = self
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(self.name),
                    source: wgpu::ShaderSource::Wgsl(shaders::compose(k).into()),
                });
            let pl = self
                .device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(self.entry),
                    bind_group_layouts: &[Some(&self.layout)],
                    immediate_size: 0,
                });
            self.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(self.entry),
                    layout: Some(&pl),
                    module: &module,
                    entry_point: Some(self.entry),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &self.constants,
                        ..Default::default()
                    },
                    cache: None,
                })
        })
    }

    /// Whether the pipeline has been compiled (tests).
    #[cfg(test)]
    pub(super) fn compiled(&self) -> bool {
        self.pipeline.get().is_some()
    }
}

pub(super) struct Pipelines {
    pub(super) contact: ContactPipes,
    pub(super) reduce_blocks: Pipe,
    pub(super) reduce: Pipe,
    pub(super) commit: Pipe,
    pub(super) deposit: Pipe,
    pub(super) relax: Pipe,
    /// `relax` built with DEPOSIT = true (a step's first sweep), on `relax`'s layout.
    pub(super) relax_deposit: Pipe,
    pub(super) pool: Pipe,
    pub(super) render: Pipe,
}

/// The contact kernel's four variants, on one bind-group layout: evaluation or fused step
/// (FUSED), general or for the tiles one footprint reaches (SINGLE, contact.wgsl).
pub(super) struct ContactPipes {
    pub(super) eval: Pipe,
    pub(super) fused: Pipe,
    pub(super) single: Pipe,
    pub(super) single_fused: Pipe,
}

impl ContactPipes {
    pub(super) fn new(device: &wgpu::Device, f: Features) -> Self {
        let eval = build_pipe(device, "contact", "contact", f);
        let variant = |fused: bool, single: bool| {
            let l = eval.layout.clone();
            build_contact_variant(device, f, fused, single, l)
        };
        let (fused, single, single_fused) = (
            variant(true, false),
            variant(false, true),
            variant(true, true),
        );
        ContactPipes {
            eval,
            fused,
            single,
            single_fused,
        }
    }

    pub(super) fn pick(&self, fused: bool, single: bool) -> &Pipe {
        match (fused, single) {
            (false, false) => &self.eval,
            (true, false) => &self.fused,
            (false, true) => &self.single,
            (true, true) => &self.single_fused,
        }
    }
}

/// What the contact and commit pipelines are specialised for: one flag per WGSL
/// `override` switch in soil.wgsl (kept in sync with it; `tests/layout.rs` checks the
/// names). Each switch guards a run-time test of the same flag, so the all-on set
/// ([`Features::ALL`], the other pipelines' set) is right for any input, and a
/// specialised set compiles out what the soil and footprints do not use: the software
/// adapter executes the body of every branch whether or not a lane takes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Features {
    pub(super) bulldozing: bool,
    pub(super) flow: bool,
    pub(super) peat: bool,
    pub(super) rutted_reload: bool,
    pub(super) wong: bool,
    pub(super) ssp: bool,
    pub(super) reece: bool,
    pub(super) baek: bool,
    pub(super) residual: bool,
    pub(super) grouser_plates: bool,
    pub(super) trapezoid: bool,
    pub(super) round_ends: bool,
    pub(super) varying: bool,
    pub(super) layers: bool,
    pub(super) belt: bool,
}

impl Features {
    pub(super) const ALL: Features = Features {
        bulldozing: true,
        flow: true,
        peat: true,
        rutted_reload: true,
        wong: true,
        ssp: true,
        reece: true,
        baek: true,
        residual: true,
        grouser_plates: true,
        trapezoid: true,
        round_ends: true,
        varying: true,
        layers: true,
        belt: true,
    };

    /// The features the soils and footprints `fps` use (a model flag is on when any soil
    /// uses it); with no footprints (soil flow alone) the shape flags of `prev` are kept,
    /// since no footprint is evaluated.
    pub(super) fn of(soils: &SoilTable, fps: &[Footprint], prev: Features) -> Self {
        use crate::soil::*;
        let any = |f: &dyn Fn(&SoilGpu) -> bool| soils.iter().any(f);
        let s = &soils[0];
        let (grouser_plates, trapezoid, round_ends, belt) = if fps.is_empty() {
            (
                prev.grouser_plates,
                prev.trapezoid,
                prev.round_ends,
                prev.belt,
            )
        } else {
            (
                fps.iter().any(|f| f.grouser_pitch > 0.0),
                fps.iter().any(|f| f.trap_len > 0.0),
                fps.iter().any(|f| f.r_front > 0.0 || f.r_rear > 0.0),
                fps.iter().any(|f| f.belt != 0),
            )
        };
        Features {
            bulldozing: s.bulldozing == BULLDOZING_PASSIVE,
            flow: s.flow_fraction > 0.0,
            peat: any(&|s| s.pressure_model == PRESSURE_PEAT),
            rutted_reload: any(&|s| s.reload_law == RELOAD_RUTTED),
            wong: any(&|s| s.shear_model == SHEAR_WONG),
            ssp: any(&|s| s.shear_model == SHEAR_SSP),
            reece: any(&|s| s.slip_sinkage == SLIP_REECE),
            baek: any(&|s| s.slip_sinkage == SLIP_BAEK),
            residual: any(&|s| s.residual_on_sheared == 1),
            grouser_plates,
            trapezoid,
            round_ends,
            varying: soils.iter().any(|x| x != s),
            layers: any(&|s| s.n_layers > 0),
            belt,
        }
    }

    /// The pipeline constants, by their WGSL names.
    pub(super) fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |v: bool| v as u32 as f64;
        vec![
            ("BULLDOZING", b(self.bulldozing)),
            ("FLOW", b(self.flow)),
            ("PEAT", b(self.peat)),
            ("RUTTED_RELOAD", b(self.rutted_reload)),
            ("WONG", b(self.wong)),
            ("SSP", b(self.ssp)),
            ("REECE", b(self.reece)),
            ("BAEK", b(self.baek)),
            ("RESIDUAL", b(self.residual)),
            ("GROUSER_PLATES", b(self.grouser_plates)),
            ("TRAPEZOID", b(self.trapezoid)),
            ("ROUND_ENDS", b(self.round_ends)),
            ("VARYING", b(self.varying)),
            ("LAYERS", b(self.layers)),
            ("BELT", b(self.belt)),
        ]
    }
}

/// The WGSL names of the feature switches (for the layout test).
pub fn feature_switches() -> Vec<&'static str> {
    let mut v: Vec<&'static str> = Features::ALL.constants().iter().map(|c| c.0).collect();
    v.push("FUSED");
    v.push("SINGLE");
    v.push("DEPOSIT");
    v
}

/// The pipe of entry point `entry` of kernel `name` specialised for `f`, with its own layout
/// (compiled on first use).
pub(super) fn build_pipe(
    device: &wgpu::Device,
    name: &'static str,
    entry: &'static str,
    f: Features,
) -> Pipe {
    let bindings = entry_bindings(name, entry);
    let layout = bind::layout(device, entry, bindings);
    build_pipe_with(device, name, entry, f, &[], layout)
}

/// A variant of the contact kernel (FUSED, SINGLE) specialised for `f` on `layout`.
pub(super) fn build_contact_variant(
    device: &wgpu::Device,
    f: Features,
    fused: bool,
    single: bool,
    layout: wgpu::BindGroupLayout,
) -> Pipe {
    let switches = [
        ("FUSED", fused as u32 as f64),
        ("SINGLE", single as u32 as f64),
    ];
    build_pipe_with(device, "contact", "contact", f, &switches, layout)
}

pub(super) fn entry_bindings(name: &str, entry: &str) -> &'static [bind::Binding] {
    shaders::kernel(name)
        .entries
        .iter()
        .find(|(e, _)| *e == entry)
        .map(|(_, b)| *b)
        .expect("entry points are registered with their kernel")
}

/// The pipe of entry point `entry` of kernel `name` specialised for `f` and the kernel's own
/// `switches` (the contact kernel's FUSED and SINGLE; absent ones keep their defaults) on
/// an existing bind-group `layout`, so that the bind groups made for one variant serve the
/// others.
pub(super) fn build_pipe_with(
    device: &wgpu::Device,
    name: &'static str,
    entry: &'static str,
    f: Features,
    switches: &[(&'static str, f64)],
    layout: wgpu::BindGroupLayout,
) -> Pipe {
    let mut constants = f.constants();
    constants.extend_from_slice(switches);
    Pipe {
        pipeline: OnceLock::new(),
        layout,
        bindings: entry_bindings(name, entry),
        device: device.clone(),
        name,
        entry,
        constants,
    }
}

/// The innermost cause of a device message (its last line), at most 200 characters:
/// wgpu's reports carry a multi-line chain of labels and spans a user cannot act on.
pub(super) fn innermost_cause(msg: &str) -> String {
    let line = msg
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim();
    let mut out: String = line.chars().take(200).collect();
    if line.chars().count() > 200 {
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    /// Opening the kernels compiles nothing; a pipeline compiles on its first use, once,
    /// and the others stay as they were. (Needs an adapter: lavapipe in CI.)
    #[test]
    fn pipelines_compile_on_first_use() {
        let ctx = crate::adapter::open(crate::adapter::AdapterChoice::Auto)
            .expect("an adapter (lavapipe in CI)");
        let k = ctx.kernels().expect("kernels");
        let p = &k.pipes;
        let all = |p: &super::Pipelines| {
            [
                &p.contact.eval,
                &p.contact.fused,
                &p.contact.single,
                &p.contact.single_fused,
                &p.reduce_blocks,
                &p.reduce,
                &p.commit,
                &p.deposit,
                &p.relax,
                &p.relax_deposit,
                &p.pool,
                &p.render,
            ]
            .map(|x| x.compiled())
        };
        assert_eq!(all(p), [false; 12]);
        let first = p.contact.single_fused.pipeline().clone();
        assert_eq!(p.contact.single_fused.pipeline(), &first);
        let mut want = [false; 12];
        want[3] = true;
        assert_eq!(all(p), want);
        k.check("compiling the fused single-footprint contact kernel")
            .expect("it compiles");
    }
}
