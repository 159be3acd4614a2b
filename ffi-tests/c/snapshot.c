/* Snapshots through the C API: sphgas_write_snapshot() writes the gas as
 * it is now in each format (the Rust side reads the files back and
 * compares them with the ids and densities handed out here); an unknown
 * format code, NULL arguments and an unwritable path are refused with a
 * status and the reason, and leave the simulation as it was. */
#include <stdint.h>
#include "check.h"

/* The scene at `scene_path` run to t = 0.02, then written to `csv`, `vtk`
 * and `hdf5`; its ids and densities (in the library's order) are copied
 * to `ids` / `density` (room for `capacity`), their count to `*count`
 * and the time to `*time`. */
int ctest_write_snapshots(const char *scene_path, const char *csv, const char *vtk,
                          const char *hdf5, const char *bad_dir, size_t capacity, uint64_t *ids,
                          double *density, size_t *count, double *time) {
    SphgasSim *sim = NULL;
    size_t n, len;
    const double *rho;
    uint64_t steps;
    CHECK_OK(sphgas_create_from_scene_file(scene_path, &sim));
    CHECK_OK(sphgas_advance_to(sim, 0.02, NULL));
    CHECK_OK(sphgas_write_snapshot(sim, csv, SPHGAS_FORMAT_CSV));
    CHECK_OK(sphgas_write_snapshot(sim, vtk, SPHGAS_FORMAT_VTK));
    CHECK_OK(sphgas_write_snapshot(sim, hdf5, SPHGAS_FORMAT_HDF5));

    /* Refusals change nothing. */
    steps = sphgas_step_count(sim);
    CHECK_STATUS(sphgas_write_snapshot(sim, csv, 3), SPHGAS_ERROR_INVALID_ARGUMENT);
    CHECK_MESSAGE("SPHGAS_FORMAT_HDF5 (2), got 3");
    CHECK_STATUS(sphgas_write_snapshot(sim, csv, (SphgasFormat)-1), SPHGAS_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sphgas_write_snapshot(NULL, csv, SPHGAS_FORMAT_CSV), SPHGAS_ERROR_NULL_POINTER);
    CHECK_STATUS(sphgas_write_snapshot(sim, NULL, SPHGAS_FORMAT_CSV), SPHGAS_ERROR_NULL_POINTER);
    CHECK_MESSAGE("path");
    CHECK_STATUS(sphgas_write_snapshot(sim, bad_dir, SPHGAS_FORMAT_HDF5), SPHGAS_ERROR_IO);
    CHECK_MESSAGE(bad_dir);
    CHECK(sphgas_step_count(sim) == steps && sphgas_time(sim) == 0.02);

    n = sphgas_particle_count(sim);
    CHECK(n > 0 && n <= capacity);
    rho = sphgas_field_view(sim, SPHGAS_FIELD_DENSITY, &len);
    CHECK(rho != NULL && len == n);
    memcpy(density, rho, n * sizeof *density);
    CHECK_OK(sphgas_read_ids(sim, ids, n));
    *count = n;
    *time = sphgas_time(sim);
    sphgas_destroy(sim);
    return 0;
}

/* On a full disk (`dir` on a file system with less room than a snapshot):
 * sphgas_write_snapshot() and sphgas_checkpoint_save() fail with
 * SPHGAS_ERROR_IO naming the file and the reason; the simulation is as it
 * was and steps on. */
int ctest_full_disk(const char *scene_path, const char *snapshot, const char *checkpoint) {
    SphgasSim *sim = NULL;
    uint64_t steps;
    double t;
    CHECK_OK(sphgas_create_from_scene_file(scene_path, &sim));
    CHECK_OK(sphgas_advance_to(sim, 0.01, NULL));
    steps = sphgas_step_count(sim);
    t = sphgas_time(sim);
    CHECK_STATUS(sphgas_write_snapshot(sim, snapshot, SPHGAS_FORMAT_CSV), SPHGAS_ERROR_IO);
    CHECK_MESSAGE(snapshot);
    CHECK_MESSAGE("No space left on device");
    CHECK_STATUS(sphgas_checkpoint_save(sim, checkpoint), SPHGAS_ERROR_IO);
    CHECK_MESSAGE("No space left on device");
    CHECK(sphgas_step_count(sim) == steps && sphgas_time(sim) == t);
    CHECK_OK(sphgas_advance_to(sim, 0.02, NULL));
    CHECK(sphgas_step_count(sim) > steps);
    sphgas_destroy(sim);
    return 0;
}
