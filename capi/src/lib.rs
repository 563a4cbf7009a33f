//! `librutgrid`: rutgrid's terrain (the soil grid with contact bodies, `src/terrain.rs`) for
//! C and anything that calls C (an FMU, a multibody tool's user subroutine).
//!
//! Handles are opaque. A call that fails returns a negative code (or a null handle) and
//! leaves its one-line message, the one the CLI would print, for [`rutgrid_last_error`] on
//! the calling thread. No panic and no wgpu message crosses the boundary: every call runs
//! inside `catch_unwind`, and the adapter is opened with Mesa kept quiet.
//!
//! Thread safety: a handle may be used from any thread, one call at a time (calls on one
//! handle must not overlap); different handles may be used from different threads at
//! once.

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use core_lib::adapter::{self, AdapterChoice};
use core_lib::footprint::{FootprintPose, FootprintShape};
use core_lib::terrain::{BodyId, Terrain};
use core_lib::Params;

mod fmi2;

/// Success.
pub const RUTGRID_OK: i32 = 0;
/// The call failed; `rutgrid_last_error()` says why.
pub const RUTGRID_ERROR: i32 = -1;

/// A terrain and its contact bodies (opaque).
pub struct RutgridTerrain {
    terrain: Terrain,
}

/// A body's state for the next step, world frame: the centre of its lower run's bottom
/// [m], yaw, pitch (nose up > 0), roll (left side up > 0) [rad], the centre's velocity
/// [m/s], the angular velocity [rad/s], the belt speed relative to the frame [m/s] (> 0
/// drives forward) and the slip [-] (read by Reece's slip sinkage).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct RutgridBodyState {
    pub center_m: [f32; 3],
    pub yaw: f32,
    pub pitch: f32,
    pub roll: f32,
    pub velocity_mps: [f32; 3],
    pub omega_rps: [f32; 3],
    pub belt_mps: f32,
    pub slip: f32,
}

/// A body's wrench and contact diagnostics, world frame: the soil's force [N] and its
/// moment about the body's centre [N·m], the normal load [N], the thrust along the track
/// [N], the grid's resistance along it [N], the loaded area [m²], the sinkage of the lower
/// run's front and rear ends below the original surface [m], and the slip [-].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct RutgridWrench {
    pub force_n: [f32; 3],
    pub moment_nm: [f32; 3],
    pub normal_n: f32,
    pub thrust_n: f32,
    pub resistance_n: f32,
    pub area_m2: f32,
    pub sinkage_front_m: f32,
    pub sinkage_rear_m: f32,
    pub slip: f32,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

pub(crate) fn set_error(msg: &str) {
    // A message never holds a NUL; should one, it is cut there.
    let m = CString::new(msg.split('\0').next().unwrap_or_default()).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = m);
}

/// The calling thread's last error message.
pub(crate) fn last_error_text() -> String {
    LAST_ERROR.with(|e| e.borrow().to_string_lossy().into_owned())
}

/// Run `f`, turning an error or a panic into `on_error` and the thread's last error.
pub(crate) fn guarded<T>(on_error: T, f: impl FnOnce() -> Result<T, String>) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => v,
        Ok(Err(msg)) => {
            set_error(&msg);
            on_error
        }
        Err(_) => {
            set_error("internal error (a panic inside librutgrid); please report it");
            on_error
        }
    }
}

fn one_line(e: core_lib::Error) -> String {
    core_lib::error::one_line(&e)
}

/// # Safety
/// `s` is null or a NUL-terminated string.
pub(crate) unsafe fn text<'a>(s: *const c_char, what: &str) -> Result<&'a str, String> {
    if s.is_null() {
        return Err(format!("{what}: a null pointer"));
    }
    CStr::from_ptr(s)
        .to_str()
        .map_err(|_| format!("{what}: not UTF-8"))
}

/// The message of the last call that failed on this thread ("" if none): valid until the
/// thread's next failing call.
#[no_mangle]
pub extern "C" fn rutgrid_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// A terrain from the scene file `scene_path` (its `[terrain]`, `[soil]`, `[[soils]]` and
/// `[soil_map]`; body tables are not used) on `adapter` ("auto", "gpu", "software" or
/// "cpu": the CPU twins, no Vulkan needed). Null on failure.
///
/// # Safety
/// `scene_path` and `adapter` are NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn rutgrid_terrain_new(
    scene_path: *const c_char,
    adapter: *const c_char,
) -> *mut RutgridTerrain {
    guarded(std::ptr::null_mut(), || {
        // This library's refusals name its own arguments (see core_lib::face).
        core_lib::face::set(core_lib::face::Face::C);
        let path = text(scene_path, "scene_path")?;
        let choice: AdapterChoice = text(adapter, "adapter")?.parse()?;
        let p = Params::load(std::path::Path::new(path), &[]).map_err(one_line)?;
        let _ = adapter::prepare_mesa();
        let kernels = adapter::open_kernels(choice).map_err(one_line)?;
        let terrain = Terrain::new(&p, kernels).map_err(one_line)?;
        Ok(Box::into_raw(Box::new(RutgridTerrain { terrain })))
    })
}

/// Free a terrain (null is ignored).
///
/// # Safety
/// `t` is null or a handle from [`rutgrid_terrain_new`], not used after this call.
#[no_mangle]
pub unsafe extern "C" fn rutgrid_terrain_free(t: *mut RutgridTerrain) {
    if !t.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(t))));
    }
}

/// # Safety
/// `t` is null or a live handle.
unsafe fn handle<'a>(t: *mut RutgridTerrain) -> Result<&'a mut Terrain, String> {
    t.as_mut()
        .map(|h| &mut h.terrain)
        .ok_or_else(|| "terrain: a null handle".to_string())
}

/// Add a track's lower run (with both radii 0, a flat plate): straight length and width
/// [m], front and rear wheel radii [m], grouser height [m]. Returns its id (0, 1, …; at
/// most 8 bodies), or [`RUTGRID_ERROR`].
///
/// # Safety
/// `t` is a live handle.
#[no_mangle]
pub unsafe extern "C" fn rutgrid_terrain_add_track(
    t: *mut RutgridTerrain,
    length_m: f32,
    width_m: f32,
    r_front_m: f32,
    r_rear_m: f32,
    grouser_h_m: f32,
) -> i32 {
    guarded(RUTGRID_ERROR, || {
        let t = handle(t)?;
        let mut shape = FootprintShape::plate(length_m, width_m);
        shape.r_front = r_front_m;
        shape.r_rear = r_rear_m;
        shape.grouser_h = grouser_h_m;
        Ok(t.add_body(shape).map_err(one_line)?.0 as i32)
    })
}

/// Set body `id`'s state for the next step or evaluation. Returns [`RUTGRID_OK`] or
/// [`RUTGRID_ERROR`].
///
/// # Safety
/// `t` is a live handle and `state` points to a [`RutgridBodyState`].
#[no_mangle]
pub unsafe extern "C" fn rutgrid_terrain_set_state(
    t: *mut RutgridTerrain,
    id: i32,
    state: *const RutgridBodyState,
) -> i32 {
    guarded(RUTGRID_ERROR, || {
        let t = handle(t)?;
        let s = state.as_ref().ok_or("state: a null pointer")?;
        let v = |a: [f32; 3]| glam::Vec3::from_array(a);
        let id = body(t, id)?;
        let pose = FootprintPose {
            center: v(s.center_m),
            yaw: s.yaw,
            pitch: s.pitch,
            roll: s.roll,
            velocity: v(s.velocity_mps),
            omega: v(s.omega_rps),
            v_belt: s.belt_mps,
            slip: s.slip,
            belt_phase: 0.0,
        };
        t.set_state(id, pose).map_err(one_line)?;
        Ok(RUTGRID_OK)
    })
}

/// `rutgrid_terrain_step` and `_evaluate`: `call` over `dt_s` on handle `t`, each body's
/// wrench and diagnostics written to `out`.
///
/// # Safety
/// As [`rutgrid_terrain_step`].
unsafe fn wrench_call(
    t: *mut RutgridTerrain,
    dt_s: f32,
    out: *mut RutgridWrench,
    n_out: usize,
    call: fn(&mut Terrain, f32) -> Result<Vec<core_lib::Wrench>, core_lib::Error>,
) -> i32 {
    guarded(RUTGRID_ERROR, || {
        let t = handle(t)?;
        // The room is checked before the call: a refused step leaves the soil as it was.
        check_room(t.n_bodies(), out, n_out)?;
        let w = call(t, dt_s).map_err(one_line)?;
        write_wrenches(&w, &t.all_diagnostics(), out, n_out)
    })
}

/// `out` has room for `n` wrenches.
fn check_room(n: usize, out: *mut RutgridWrench, n_out: usize) -> Result<(), String> {
    if n > n_out || (out.is_null() && n > 0) {
        return Err(format!(
            "out: room for {n_out} wrenches, the terrain has {n} bodies"
        ));
    }
    Ok(())
}

fn write_wrenches(
    w: &[core_lib::Wrench],
    diag: &[core_lib::terrain::Diagnostics],
    out: *mut RutgridWrench,
    n_out: usize,
) -> Result<i32, String> {
    check_room(w.len(), out, n_out)?;
    for (k, (x, d)) in w.iter().zip(diag).enumerate() {
        let r = RutgridWrench {
            force_n: x.force.to_array(),
            moment_nm: x.moment.to_array(),
            normal_n: x.normal(),
            thrust_n: x.thrust(),
            resistance_n: x.r_grid(),
            area_m2: x.area,
            sinkage_front_m: d.sinkage_front_m,
            sinkage_rear_m: d.sinkage_rear_m,
            slip: d.slip,
        };
        // SAFETY: the caller gave room for n_out ≥ w.len() wrenches at `out`.
        unsafe { out.add(k).write(r) };
    }
    Ok(w.len() as i32)
}

/// Step the soil over `dt_s` [s] with every body in its current state (the soil's history
/// updated) and write each body's wrench to `out` (room for `n_out`, in id order). Returns
/// the number written, or [`RUTGRID_ERROR`].
///
/// # Safety
/// `t` is a live handle and `out` has room for `n_out` [`RutgridWrench`]es.
#[no_mangle]
pub unsafe extern "C" fn rutgrid_terrain_step(
    t: *mut RutgridTerrain,
    dt_s: f32,
    out: *mut RutgridWrench,
    n_out: usize,
) -> i32 {
    wrench_call(t, dt_s, out, n_out, Terrain::step)
}

/// As [`rutgrid_terrain_step`], without changing the soil (a trial: a Newton iteration, a
/// bisection).
///
/// # Safety
/// As [`rutgrid_terrain_step`].
#[no_mangle]
pub unsafe extern "C" fn rutgrid_terrain_evaluate(
    t: *mut RutgridTerrain,
    dt_s: f32,
    out: *mut RutgridWrench,
    n_out: usize,
) -> i32 {
    wrench_call(t, dt_s, out, n_out, Terrain::evaluate)
}

/// The body id `id` of handle `t`'s terrain, refused with the terrain's message when there
/// is no such body.
fn body(t: &Terrain, id: i32) -> Result<BodyId, String> {
    t.body_id(id as i64).map_err(one_line)
}

/// Give body `id` a belt lower run (docs/physics.md, "Track systems"): `n` heights [m] at
/// `heights_m` above the straight run's line, at evenly spaced nodes from its rear end to
/// its front end, linear between them (2 to 128 nodes, each height finite and within ± the
/// straight run's length; `n` = 0: a rigid run again). The next steps and evaluations press
/// the soil with that shape, and
/// [`rutgrid_terrain_belt_rows`] gives the run's load by node. Returns [`RUTGRID_OK`] or
/// [`RUTGRID_ERROR`].
///
/// # Safety
/// `t` is a live handle and `heights_m` points to `n` floats (it may be null when `n` is 0).
#[no_mangle]
pub unsafe extern "C" fn rutgrid_terrain_set_belt(
    t: *mut RutgridTerrain,
    id: i32,
    heights_m: *const f32,
    n: usize,
) -> i32 {
    guarded(RUTGRID_ERROR, || {
        let t = handle(t)?;
        let id = body(t, id)?;
        let max = core_lib::wrench::MAX_BELT_NODES;
        if n == 1 || n > max {
            return Err(format!(
                "body {}: belt profile of {n} nodes; allowed 2 to {max} (or 0 for a rigid run)",
                id.0
            ));
        }
        let heights: &[f32] = if n == 0 {
            &[]
        } else if heights_m.is_null() {
            return Err("heights_m: a null pointer".into());
        } else {
            // SAFETY: the caller gave `n` floats at `heights_m`, n ≤ MAX_BELT_NODES.
            std::slice::from_raw_parts(heights_m, n)
        };
        t.set_belt(id, heights).map_err(one_line)?;
        Ok(RUTGRID_OK)
    })
}

/// Body `id`'s load by belt node in the last step or evaluation, rear end first: per node
/// its pressure force [N] and its shear force along the track [N], written as pairs to
/// `out` (room for `n_out` pairs, 2·`n_out` doubles). The cells count toward the node
/// nearest their along-run position on the straight run; the end wheels' arcs are in no
/// row. Returns the number of nodes written (0 for a rigid run or before any step), or
/// [`RUTGRID_ERROR`] (also when `n_out` is less than the profile's node count).
///
/// # Safety
/// `t` is a live handle and `out` has room for 2·`n_out` doubles.
#[no_mangle]
pub unsafe extern "C" fn rutgrid_terrain_belt_rows(
    t: *mut RutgridTerrain,
    id: i32,
    out: *mut f64,
    n_out: usize,
) -> i32 {
    guarded(RUTGRID_ERROR, || {
        let t = handle(t)?;
        let id = body(t, id)?;
        let rows = t.belt_rows(id).map_err(one_line)?.unwrap_or_default();
        if rows.len() > n_out || (out.is_null() && !rows.is_empty()) {
            return Err(format!(
                "out: room for {n_out} belt nodes, body {} has {}",
                id.0,
                rows.len()
            ));
        }
        for (i, r) in rows.iter().enumerate() {
            // SAFETY: the caller gave room for 2·n_out ≥ 2·rows.len() doubles at `out`.
            out.add(2 * i).write(r[0]);
            out.add(2 * i + 1).write(r[1]);
        }
        Ok(rows.len() as i32)
    })
}
