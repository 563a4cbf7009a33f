/* A C client of librutgrid (capi/include/rutgrid.h): a plate pressed into the terrain of
 * tests/scenes/terrain_only.toml until it carries its load, its sinkage checked against
 * Bekker's closed form, then a track driven at 20 % slip for a second, then that track
 * pressed as a belt lower run whose middle is raised off the soil.
 *
 *   cc examples/c/plate_and_track.c -I capi/include -L target/release -lrutgrid -lm
 *   LD_LIBRARY_PATH=target/release ./a.out tests/scenes/terrain_only.toml cpu
 *
 * Exits 0 when the sinkage agrees with Bekker's to 0.1 %, the track pulls forward, the
 * raised middle of the belt carries nothing and a refused step leaves the soil as it was. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rutgrid.h"

/* The scene's soil (kc, kphi, n) and the plate: 0.40 x 0.20 m, centred on the origin so its
 * edges lie on cell edges (it covers whole cells). */
static const double KC = 810.0, KPHI = 3.88e4, N = 0.48, L = 0.40, B = 0.20;

static int fail(const char *what) {
    fprintf(stderr, "%s: %s\n", what, rutgrid_last_error());
    return 1;
}

int main(int argc, char **argv) {
    const char *scene = argc > 1 ? argv[1] : "tests/scenes/terrain_only.toml";
    const char *adapter = argc > 2 ? argv[2] : "auto";
    RutgridTerrain *t = rutgrid_terrain_new(scene, adapter);
    if (!t) return fail("rutgrid_terrain_new");

    /* The plate's static sinkage under 2 kN: bisection on its depth, each depth a static
     * press (dt = 0) that leaves the soil as it was. */
    int plate = rutgrid_terrain_add_track(t, (float)L, (float)B, 0.0f, 0.0f, 0.0f);
    if (plate < 0) return fail("add_track (plate)");
    const double load = 2000.0;
    RutgridWrench w[8];
    double lo = 0.0, hi = 0.5;
    for (int i = 0; i < 40; i++) {
        double z = 0.5 * (lo + hi);
        RutgridBodyState s;
        memset(&s, 0, sizeof s);
        s.center_m[2] = (float)-z;
        if (rutgrid_terrain_set_state(t, plate, &s) != RUTGRID_OK) return fail("set_state");
        if (rutgrid_terrain_evaluate(t, 0.0f, w, 8) != 1) return fail("evaluate");
        if (w[0].force_n[2] > load) hi = z; else lo = z;
    }
    double z = 0.5 * (lo + hi);
    double bekker = pow(load / (L * B * (KC / B + KPHI)), 1.0 / N);
    printf("plate: sinkage %.6f m under %.0f N; Bekker %.6f m (%.2e)\n", z, load, bekker,
           fabs(z - bekker) / bekker);

    /* A track beside it (1.0 x 0.3 m, 0.1 m wheels), 0.05 m deep, belt at 0.5 m/s, ground
     * speed 0.4 m/s: 20 % slip, stepped for one second. */
    int track = rutgrid_terrain_add_track(t, 1.0f, 0.3f, 0.1f, 0.1f, 0.0f);
    if (track < 0) return fail("add_track (track)");
    RutgridBodyState s;
    memset(&s, 0, sizeof s);
    s.center_m[0] = -0.3f;
    s.center_m[1] = 0.3f;
    s.center_m[2] = -0.05f;
    s.velocity_mps[0] = 0.4f;
    s.belt_mps = 0.5f;
    s.slip = 0.2f;
    RutgridBodyState lifted;
    memset(&lifted, 0, sizeof lifted);
    lifted.center_m[2] = 1.0f; /* the plate off the ground */
    if (rutgrid_terrain_set_state(t, plate, &lifted) != RUTGRID_OK) return fail("set_state");
    const float dt = 0.01f;
    for (int k = 0; k < 100; k++) {
        if (rutgrid_terrain_set_state(t, track, &s) != RUTGRID_OK) return fail("set_state");
        if (rutgrid_terrain_step(t, dt, w, 8) != 2) return fail("step");
        s.center_m[0] += s.velocity_mps[0] * dt;
    }
    printf("track: thrust %.1f N, normal %.1f N, resistance %.1f N at 20 %% slip\n",
           w[1].thrust_n, w[1].normal_n, w[1].resistance_n);

    /* The track as a belt lower run of 21 nodes: flat, then with its middle raised 2 cm
     * (off the soil the straight run pressed 5 cm deep), each pressed once without
     * changing the soil; the middle node's load falls to nothing. */
    enum { NODES = 21 };
    float heights[NODES] = {0};
    double rows[2 * NODES];
    if (rutgrid_terrain_set_belt(t, track, heights, NODES) != RUTGRID_OK) return fail("set_belt");
    if (rutgrid_terrain_evaluate(t, 0.0f, w, 8) != 2) return fail("evaluate");
    if (rutgrid_terrain_belt_rows(t, track, rows, NODES) != NODES) return fail("belt_rows");
    double flat_mid = rows[2 * (NODES / 2)], flat_sum = 0.0;
    for (int i = 0; i < NODES; i++) flat_sum += rows[2 * i];
    for (int i = NODES / 2 - 2; i <= NODES / 2 + 2; i++) heights[i] = 0.02f;
    if (rutgrid_terrain_set_belt(t, track, heights, NODES) != RUTGRID_OK) return fail("set_belt");
    if (rutgrid_terrain_evaluate(t, 0.0f, w, 8) != 2) return fail("evaluate");
    if (rutgrid_terrain_belt_rows(t, track, rows, NODES) != NODES) return fail("belt_rows");
    double raised_mid = rows[2 * (NODES / 2)];
    printf("belt: rows carry %.1f N flat; middle node %.1f N flat, %.1f N raised\n", flat_sum,
           flat_mid, raised_mid);
    int belt_ok = flat_mid > 0.0 && raised_mid < 0.01 * flat_mid && flat_sum > 0.0;
    /* A profile of one node is no profile, and is refused. */
    if (rutgrid_terrain_set_belt(t, track, heights, 1) != RUTGRID_ERROR) return 1;
    printf("refused: %s\n", rutgrid_last_error());

    /* A step with room for one wrench of two is refused before it runs: the soil stays as
     * it was, the same evaluation before and after. */
    if (rutgrid_terrain_evaluate(t, dt, w, 8) != 2) return fail("evaluate");
    RutgridWrench before = w[1];
    if (rutgrid_terrain_step(t, dt, w, 1) != RUTGRID_ERROR) return 1;
    printf("refused: %s\n", rutgrid_last_error());
    if (rutgrid_terrain_evaluate(t, dt, w, 8) != 2) return fail("evaluate");
    if (memcmp(&w[1], &before, sizeof before) != 0) return 1;

    /* A body that was never added is refused, and says so. */
    if (rutgrid_terrain_set_state(t, 7, &s) != RUTGRID_ERROR) return 1;
    printf("refused: %s\n", rutgrid_last_error());
    rutgrid_terrain_free(t);
    return fabs(z - bekker) / bekker < 1e-3 && w[1].thrust_n > 0.0f && belt_ok ? 0 : 1;
}
