/* librutgrid: rutgrid's terrain for C. Made by cbindgen from capi/src/lib.rs
 * (capi/tests/header.rs checks it); do not edit. */

#ifndef RUTGRID_H
#define RUTGRID_H

#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>

/**
 * Success.
 */
#define RUTGRID_OK 0

/**
 * The call failed; `rutgrid_last_error()` says why.
 */
#define RUTGRID_ERROR -1

/**
 * A terrain and its contact bodies (opaque).
 */
typedef struct RutgridTerrain RutgridTerrain;

/**
 * A body's state for the next step, world frame: the centre of its lower run's bottom
 * [m], yaw, pitch (nose up > 0), roll (left side up > 0) [rad], the centre's velocity
 * [m/s], the angular velocity [rad/s], the belt speed relative to the frame [m/s] (> 0
 * drives forward) and the slip [-] (read by Reece's slip sinkage).
 */
typedef struct RutgridBodyState {
  float center_m[3];
  float yaw;
  float pitch;
  float roll;
  float velocity_mps[3];
  float omega_rps[3];
  float belt_mps;
  float slip;
} RutgridBodyState;

/**
 * A body's wrench and contact diagnostics, world frame: the soil's force [N] and its
 * moment about the body's centre [N·m], the normal load [N], the thrust along the track
 * [N], the grid's resistance along it [N], the loaded area [m²], the sinkage of the lower
 * run's front and rear ends below the original surface [m], and the slip [-].
 */
typedef struct RutgridWrench {
  float force_n[3];
  float moment_nm[3];
  float normal_n;
  float thrust_n;
  float resistance_n;
  float area_m2;
  float sinkage_front_m;
  float sinkage_rear_m;
  float slip;
} RutgridWrench;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

/**
 * The message of the last call that failed on this thread ("" if none): valid until the
 * thread's next failing call.
 */
const char *rutgrid_last_error(void);

/**
 * A terrain from the scene file `scene_path` (its `[terrain]`, `[soil]`, `[[soils]]` and
 * `[soil_map]`; body tables are not used) on `adapter` ("auto", "gpu", "software" or
 * "cpu": the CPU twins, no Vulkan needed). Null on failure.
 *
 * # Safety
 * `scene_path` and `adapter` are NUL-terminated strings.
 */
struct RutgridTerrain *rutgrid_terrain_new(const char *scene_path, const char *adapter);

/**
 * Free a terrain (null is ignored).
 *
 * # Safety
 * `t` is null or a handle from [`rutgrid_terrain_new`], not used after this call.
 */
void rutgrid_terrain_free(struct RutgridTerrain *t);

/**
 * Add a track's lower run (with both radii 0, a flat plate): straight length and width
 * [m], front and rear wheel radii [m], grouser height [m]. Returns its id (0, 1, …; at
 * most 8 bodies), or [`RUTGRID_ERROR`].
 *
 * # Safety
 * `t` is a live handle.
 */
int32_t rutgrid_terrain_add_track(struct RutgridTerrain *t,
                                  float length_m,
                                  float width_m,
                                  float r_front_m,
                                  float r_rear_m,
                                  float grouser_h_m);

/**
 * Set body `id`'s state for the next step or evaluation. Returns [`RUTGRID_OK`] or
 * [`RUTGRID_ERROR`].
 *
 * # Safety
 * `t` is a live handle and `state` points to a [`RutgridBodyState`].
 */
int32_t rutgrid_terrain_set_state(struct RutgridTerrain *t,
                                  int32_t id,
                                  const struct RutgridBodyState *state);

/**
 * Step the soil over `dt_s` [s] with every body in its current state (the soil's history
 * updated) and write each body's wrench to `out` (room for `n_out`, in id order). Returns
 * the number written, or [`RUTGRID_ERROR`].
 *
 * # Safety
 * `t` is a live handle and `out` has room for `n_out` [`RutgridWrench`]es.
 */
int32_t rutgrid_terrain_step(struct RutgridTerrain *t,
                             float dt_s,
                             struct RutgridWrench *out,
                             uintptr_t n_out);

/**
 * As [`rutgrid_terrain_step`], without changing the soil (a trial: a Newton iteration, a
 * bisection).
 *
 * # Safety
 * As [`rutgrid_terrain_step`].
 */
int32_t rutgrid_terrain_evaluate(struct RutgridTerrain *t,
                                 float dt_s,
                                 struct RutgridWrench *out,
                                 uintptr_t n_out);

/**
 * Give body `id` a belt lower run (docs/physics.md, "Track systems"): `n` heights [m] at
 * `heights_m` above the straight run's line, at evenly spaced nodes from its rear end to
 * its front end, linear between them (2 to 128 nodes, each height finite and within ± the
 * straight run's length; `n` = 0: a rigid run again). The next steps and evaluations press
 * the soil with that shape, and
 * [`rutgrid_terrain_belt_rows`] gives the run's load by node. Returns [`RUTGRID_OK`] or
 * [`RUTGRID_ERROR`].
 *
 * # Safety
 * `t` is a live handle and `heights_m` points to `n` floats (it may be null when `n` is 0).
 */
int32_t rutgrid_terrain_set_belt(struct RutgridTerrain *t,
                                 int32_t id,
                                 const float *heights_m,
                                 uintptr_t n);

/**
 * Body `id`'s load by belt node in the last step or evaluation, rear end first: per node
 * its pressure force [N] and its shear force along the track [N], written as pairs to
 * `out` (room for `n_out` pairs, 2·`n_out` doubles). The cells count toward the node
 * nearest their along-run position on the straight run; the end wheels' arcs are in no
 * row. Returns the number of nodes written (0 for a rigid run or before any step), or
 * [`RUTGRID_ERROR`] (also when `n_out` is less than the profile's node count).
 *
 * # Safety
 * `t` is a live handle and `out` has room for 2·`n_out` doubles.
 */
int32_t rutgrid_terrain_belt_rows(struct RutgridTerrain *t,
                                  int32_t id,
                                  double *out,
                                  uintptr_t n_out);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* RUTGRID_H */
