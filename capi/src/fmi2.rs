//! FMI 2.0 for co-simulation: the functions a tool calls on the FMU that `rutgrid fmu`
//! writes (src/fmu.rs lays out its variables). An instance is the terrain of the FMU's
//! `resources/scene.toml` with the scene's vehicle tracks as bodies. Each `fmi2DoStep`
//! sets every body's state from the inputs, steps the soil over the communication step and
//! stores every body's wrench in the outputs. No event, no state saving, no derivatives.
//! A failing call returns `fmi2Error`, tells the host's logger why, and leaves the same
//! message for `rutgrid_last_error`.

use std::ffi::{c_char, c_void, CString};

use core_lib::fmu::{BODY_STRIDE, INPUTS, OUTPUTS, OUTPUT_BASE};
use core_lib::footprint::FootprintPose;
use core_lib::terrain::{BodyId, Terrain};
use core_lib::Params;

use super::{guarded, last_error_text, set_error, text};

type Status = i32;
const OK: Status = 0;
const ERROR: Status = 3;

/// FMI 2.0's `fmi2CallbackLogger`: (environment, instance name, status, category,
/// message, …).
type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// FMI 2.0's `fmi2CallbackFunctions`, as the host passes it to `fmi2Instantiate`.
#[repr(C)]
struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: *const c_void,
    free_memory: *const c_void,
    step_finished: *const c_void,
    component_environment: *mut c_void,
}

/// Where an instance reports why a call failed: the host's logger (FMI 2.0 §2.1.5), with
/// the environment and instance name it gave. A host that shows no log still reads the
/// message through `rutgrid_last_error()`.
#[derive(Clone)]
struct Log {
    logger: Option<Logger>,
    env: *mut c_void,
    name: CString,
}

impl Log {
    /// # Safety
    /// `functions` is null or a host's `fmi2CallbackFunctions`; `name` is null or
    /// NUL-terminated.
    unsafe fn of(functions: *const c_void, name: *const c_char) -> Log {
        let f = (functions as *const CallbackFunctions).as_ref();
        Log {
            logger: f.and_then(|f| f.logger),
            env: f.map_or(std::ptr::null_mut(), |f| f.component_environment),
            name: if name.is_null() {
                CString::default()
            } else {
                std::ffi::CStr::from_ptr(name).to_owned()
            },
        }
    }

    /// Log `msg` as an error (category "logError"). The message is the logger's format
    /// string, so its '%' and '#' are doubled (FMI: "%%" and "##" stand for themselves).
    fn error(&self, msg: &str) {
        let Some(logger) = self.logger else { return };
        let text = msg.replace('%', "%%").replace('#', "##").replace('\0', "");
        let Ok(text) = CString::new(text) else { return };
        // SAFETY: the host gave this logger for this environment; every string is
        // NUL-terminated and lives through the call.
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                ERROR,
                c"logError".as_ptr(),
                text.as_ptr(),
            );
        }
    }
}

/// `st`, logging the thread's last error to instance `c`'s host where `st` is an error.
///
/// # Safety
/// `c` is null or an instance.
unsafe fn logged(c: *mut c_void, st: Status) -> Status {
    if st == ERROR {
        if let Some(inst) = (c as *const Instance).as_ref() {
            inst.log.error(&last_error_text());
        }
    }
    st
}

struct Instance {
    log: Log,
    terrain: Terrain,
    bodies: Vec<BodyId>,
    /// Per body, its track's name (its variables' prefix).
    names: Vec<String>,
    /// Per body, its inputs then its outputs.
    inputs: Vec<[f64; INPUTS.len()]>,
    outputs: Vec<[f64; OUTPUTS.len()]>,
    resources: std::path::PathBuf,
}

/// The path a `file:` URI names (`file:///a/b%20c` → `/a/b c`).
fn uri_path(uri: &str) -> Result<std::path::PathBuf, String> {
    let rest = uri
        .strip_prefix("file://")
        .or_else(|| uri.strip_prefix("file:"))
        .ok_or_else(|| format!("fmuResourceLocation {uri:?}: allowed a file: URI"))?;
    let rest = rest.strip_prefix("localhost").unwrap_or(rest);
    let mut out = Vec::new();
    let b = rest.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = std::str::from_utf8(&b[i + 1..i + 3]).unwrap_or("");
            if let Ok(v) = u8::from_str_radix(hex, 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    Ok(std::path::PathBuf::from(
        String::from_utf8(out).map_err(|_| "fmuResourceLocation: not UTF-8")?,
    ))
}

fn open(resources: &std::path::Path, log: Log) -> Result<Instance, String> {
    let scene = resources.join("scene.toml");
    let one = |e: core_lib::Error| core_lib::error::one_line(&e);
    // The FMU's refusals name what its host controls: RUTGRID_FMU_ADAPTER for the adapter.
    core_lib::face::set(core_lib::face::Face::Fmu);
    let p = Params::load(&scene, &[]).map_err(one)?;
    let choice: core_lib::adapter::AdapterChoice = std::env::var("RUTGRID_FMU_ADAPTER")
        .unwrap_or_else(|_| "auto".into())
        .parse()
        .map_err(|e: String| format!("RUTGRID_FMU_ADAPTER: {e}"))?;
    let _ = core_lib::adapter::prepare_mesa();
    let kernels = core_lib::adapter::open_kernels(choice).map_err(one)?;
    let mut terrain = Terrain::new(&p, kernels).map_err(one)?;
    let bodies = terrain.add_tracks_of(&p).map_err(one)?;
    let names = core_lib::fmu::body_names(&p).map_err(one)?;
    let n = bodies.len();
    Ok(Instance {
        log,
        terrain,
        bodies,
        names,
        inputs: vec![[0.0; INPUTS.len()]; n],
        outputs: vec![[0.0; OUTPUTS.len()]; n],
        resources: resources.to_path_buf(),
    })
}

/// # Safety
/// `c` is null or an instance from [`fmi2Instantiate`].
unsafe fn instance<'a>(c: *mut c_void) -> Result<&'a mut Instance, String> {
    (c as *mut Instance)
        .as_mut()
        .ok_or_else(|| "fmi2: a null instance".to_string())
}

/// Where value reference `vr` points: (body, input index) or (body, output index).
enum Slot {
    Input(usize, usize),
    Output(usize, usize),
}

fn slot(inst: &Instance, vr: u32) -> Result<Slot, String> {
    let (k, i) = ((vr / BODY_STRIDE) as usize, vr % BODY_STRIDE);
    let bad = || format!("value reference {vr}: no such variable");
    if k >= inst.bodies.len() {
        return Err(bad());
    }
    if (i as usize) < INPUTS.len() {
        Ok(Slot::Input(k, i as usize))
    } else if i >= OUTPUT_BASE && ((i - OUTPUT_BASE) as usize) < OUTPUTS.len() {
        Ok(Slot::Output(k, (i - OUTPUT_BASE) as usize))
    } else {
        Err(bad())
    }
}

fn status(r: Result<(), String>) -> Status {
    match r {
        Ok(()) => OK,
        Err(m) => {
            set_error(&m);
            ERROR
        }
    }
}

/// "default".
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// A co-simulation instance of the FMU whose `resources/` folder `resource_location` names
/// (a `file:` URI); null on failure. The adapter: `RUTGRID_FMU_ADAPTER` ("auto" unset).
///
/// # Safety
/// The strings are NUL-terminated; `functions` is null or the host's callbacks (its
/// logger hears every failed call's one-line reason).
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: i32,
    _guid: *const c_char,
    resource_location: *const c_char,
    functions: *const c_void,
    _visible: i32,
    _logging_on: i32,
) -> *mut c_void {
    let log = Log::of(functions, instance_name);
    let c = guarded(std::ptr::null_mut(), || {
        if fmu_type != 1 {
            return Err("fmi2Instantiate: this FMU is for co-simulation only".into());
        }
        let dir = uri_path(text(resource_location, "fmuResourceLocation")?)?;
        Ok(Box::into_raw(Box::new(open(&dir, log.clone())?)) as *mut c_void)
    });
    if c.is_null() {
        log.error(&last_error_text());
    }
    c
}

/// Free an instance (null is ignored).
///
/// # Safety
/// `c` is null or an instance, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        let _ = std::panic::catch_unwind(|| drop(Box::from_raw(c as *mut Instance)));
    }
}

/// Accepted; nothing to log.
#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(
    _c: *mut c_void,
    _on: i32,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    OK
}

/// Accepted: the terrain has no clock of its own.
#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(
    _c: *mut c_void,
    _tolerance_defined: i32,
    _tolerance: f64,
    _start: f64,
    _stop_defined: i32,
    _stop: f64,
) -> Status {
    OK
}

/// Accepted.
#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(_c: *mut c_void) -> Status {
    OK
}

/// Accepted.
#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(_c: *mut c_void) -> Status {
    OK
}

/// Accepted.
#[no_mangle]
pub extern "C" fn fmi2Terminate(_c: *mut c_void) -> Status {
    OK
}

/// Back to virgin soil, inputs and outputs 0.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    let st = guarded(ERROR, || {
        let inst = instance(c)?;
        let fresh = open(&inst.resources.clone(), inst.log.clone())?;
        *inst = fresh;
        Ok(OK)
    });
    logged(c, st)
}

/// Read reals: inputs as set, outputs as the last step left them.
///
/// # Safety
/// `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *mut f64,
) -> Status {
    let st = guarded(ERROR, || {
        let inst = instance(c)?;
        for k in 0..n {
            let v = match slot(inst, *vr.add(k))? {
                Slot::Input(b, i) => inst.inputs[b][i],
                Slot::Output(b, j) => inst.outputs[b][j],
            };
            *value.add(k) = v;
        }
        Ok(OK)
    });
    logged(c, st)
}

/// Set inputs (outputs are refused).
///
/// # Safety
/// `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *const f64,
) -> Status {
    let st = guarded(ERROR, || {
        let inst = instance(c)?;
        for k in 0..n {
            let r = *vr.add(k);
            match slot(inst, r)? {
                Slot::Input(b, i) => inst.inputs[b][i] = *value.add(k),
                Slot::Output(..) => return Err(format!("value reference {r}: an output, not set")),
            }
        }
        Ok(OK)
    });
    logged(c, st)
}

/// Step the soil over `h` [s]: every body's state from its inputs, its wrench into its
/// outputs.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, _t: f64, h: f64, _no_set_prior: i32) -> Status {
    let st = guarded(ERROR, || {
        let inst = instance(c)?;
        core_lib::terrain::check_dt("communicationStepSize", h).map_err(|e| e.to_string())?;
        for (b, &id) in inst.bodies.iter().enumerate() {
            let x = inst.inputs[b].map(|v| v as f32);
            let pose = FootprintPose {
                center: glam::Vec3::new(x[0], x[1], x[2]),
                yaw: x[3],
                pitch: x[4],
                roll: x[5],
                velocity: glam::Vec3::new(x[6], x[7], x[8]),
                omega: glam::Vec3::new(x[9], x[10], x[11]),
                v_belt: x[12],
                slip: 0.0,
                belt_phase: 0.0,
            };
            // Named by the track, as its variables are (front_left.pitch).
            inst.terrain.set_state(id, pose).map_err(|e| {
                format!("track {}: {}", inst.names[b], core_lib::error::one_line(&e))
            })?;
        }
        let w = inst
            .terrain
            .step(h as f32)
            .map_err(|e| core_lib::error::one_line(&e))?;
        let diag = inst.terrain.all_diagnostics();
        for (b, (x, d)) in w.iter().zip(&diag).enumerate() {
            let o = [
                x.force.x,
                x.force.y,
                x.force.z,
                x.moment.x,
                x.moment.y,
                x.moment.z,
                x.normal(),
                x.thrust(),
                x.r_grid(),
                x.area,
                d.sinkage_front_m,
                d.sinkage_rear_m,
                d.slip,
            ];
            inst.outputs[b] = o.map(f64::from);
        }
        Ok(OK)
    });
    logged(c, st)
}

macro_rules! refused {
    ($($name:ident($c:ident: $cty:ty $(, $arg:ident: $ty:ty)*);)*) => {
        $(
            #[doc = concat!("Not supported by this FMU: `", stringify!($name), "` returns fmi2Error.")]
            #[no_mangle]
            pub extern "C" fn $name($c: $cty $(, $arg: $ty)*) -> Status {
                $(let _ = $arg;)*
                let st = status(Err(concat!(stringify!($name), ": not supported by this FMU").into()));
                // SAFETY: the first argument of every FMI call is null or an instance.
                unsafe { logged($c as *mut c_void, st) }
            }
        )*
    };
}

refused! {
    fmi2GetInteger(c: *mut c_void, vr: *const u32, n: usize, v: *mut i32);
    fmi2GetBoolean(c: *mut c_void, vr: *const u32, n: usize, v: *mut i32);
    fmi2GetString(c: *mut c_void, vr: *const u32, n: usize, v: *mut *const c_char);
    fmi2SetInteger(c: *mut c_void, vr: *const u32, n: usize, v: *const i32);
    fmi2SetBoolean(c: *mut c_void, vr: *const u32, n: usize, v: *const i32);
    fmi2SetString(c: *mut c_void, vr: *const u32, n: usize, v: *const *const c_char);
    fmi2GetFMUstate(c: *mut c_void, s: *mut *mut c_void);
    fmi2SetFMUstate(c: *mut c_void, s: *mut c_void);
    fmi2FreeFMUstate(c: *mut c_void, s: *mut *mut c_void);
    fmi2SerializedFMUstateSize(c: *mut c_void, s: *mut c_void, size: *mut usize);
    fmi2SerializeFMUstate(c: *mut c_void, s: *mut c_void, b: *mut u8, size: usize);
    fmi2DeSerializeFMUstate(c: *mut c_void, b: *const u8, size: usize, s: *mut *mut c_void);
    fmi2GetDirectionalDerivative(c: *mut c_void, u: *const u32, nu: usize, k: *const u32, nk: usize, dk: *const f64, du: *mut f64);
    fmi2SetRealInputDerivatives(c: *mut c_void, vr: *const u32, n: usize, order: *const i32, v: *const f64);
    fmi2GetRealOutputDerivatives(c: *mut c_void, vr: *const u32, n: usize, order: *const i32, v: *mut f64);
    fmi2CancelStep(c: *mut c_void);
    fmi2GetStatus(c: *mut c_void, kind: i32, v: *mut i32);
    fmi2GetRealStatus(c: *mut c_void, kind: i32, v: *mut f64);
    fmi2GetIntegerStatus(c: *mut c_void, kind: i32, v: *mut i32);
    fmi2GetBooleanStatus(c: *mut c_void, kind: i32, v: *mut i32);
    fmi2GetStringStatus(c: *mut c_void, kind: i32, v: *mut *const c_char);
}
