/* Checkpoints through the C API: a simulation saved with
 * sphgas_checkpoint_save() and restored with sphgas_checkpoint_restore()
 * continues bit for bit as the one that was not stopped (every field and
 * id, the time and the step count); a saved body force must be set again
 * before the restored one steps; bad paths and damaged files are refused
 * with a status and the reason. */
#include <stdint.h>
#include <stdlib.h>
#include "check.h"

static const SphgasField FIELDS[] = {
    SPHGAS_FIELD_POSITION, SPHGAS_FIELD_VELOCITY, SPHGAS_FIELD_DENSITY,
    SPHGAS_FIELD_PRESSURE, SPHGAS_FIELD_INTERNAL_ENERGY, SPHGAS_FIELD_MASS,
    SPHGAS_FIELD_SMOOTHING_LENGTH, SPHGAS_FIELD_SOUND_SPEED};

static int identical(const SphgasSim *a, const SphgasSim *b) {
    size_t k, n = sphgas_particle_count(a);
    uint64_t *ia, *ib;
    int same;
    CHECK(n > 0 && n == sphgas_particle_count(b));
    CHECK(sphgas_time(a) == sphgas_time(b));
    CHECK(sphgas_step_count(a) == sphgas_step_count(b));
    for (k = 0; k < sizeof FIELDS / sizeof FIELDS[0]; k++) {
        size_t la, lb;
        const double *va = sphgas_field_view(a, FIELDS[k], &la);
        const double *vb = sphgas_field_view(b, FIELDS[k], &lb);
        CHECK(va != NULL && vb != NULL && la == lb);
        CHECK(memcmp(va, vb, la * sizeof(double)) == 0);
    }
    ia = malloc(n * sizeof *ia);
    ib = malloc(n * sizeof *ib);
    CHECK(ia != NULL && ib != NULL);
    CHECK_OK(sphgas_read_ids(a, ia, n));
    CHECK_OK(sphgas_read_ids(b, ib, n));
    same = memcmp(ia, ib, n * sizeof *ia) == 0;
    free(ia);
    free(ib);
    CHECK(same);
    return 0;
}

/* 2D gas at rest on a 16 x 16 lattice in [-1, 1]^2, free boundaries, in
 * the seed's quasi-isothermal halo: it falls in. */
static int halo_lattice(SphgasSim **out) {
    const size_t n = 16, count = 16 * 16;
    const double lo[2] = {-2.0, -2.0}, hi[2] = {2.0, 2.0}, centre[2] = {0.0, 0.0};
    double x[2 * 16 * 16], m[16 * 16], rho[16 * 16], e[16 * 16];
    size_t i, j;
    for (j = 0; j < n; j++) {
        for (i = 0; i < n; i++) {
            size_t k = j * n + i;
            x[2 * k] = -1.0 + (i + 0.5) * (2.0 / n);
            x[2 * k + 1] = -1.0 + (j + 0.5) * (2.0 / n);
            m[k] = 4.0 / count;
            rho[k] = 1.0;
            e[k] = 0.01;
        }
    }
    CHECK_OK(sphgas_create(2, out));
    CHECK_OK(sphgas_set_domain(*out, lo, hi));
    CHECK_OK(sphgas_add_particles(*out, count, x, NULL, m, rho, e));
    CHECK_OK(sphgas_set_halo(*out, 1.0, 0.3708, 1.0, 1.0, centre));
    return 0;
}

/* The scene at `scene_path` (NULL: the halo lattice) run to t1, saved to
 * `path`, run on to t2; the file restored (the halo set again when
 * `halo`) and run to t2: identical. */
int ctest_checkpoint_round_trip(const char *scene_path, const char *path, double t1, double t2,
                                int halo) {
    SphgasSim *a = NULL, *b = NULL;
    uint64_t saved_at;
    const double centre[2] = {0.0, 0.0};
    if (scene_path != NULL) {
        CHECK_OK(sphgas_create_from_scene_file(scene_path, &a));
    } else {
        CHECK_SUB(halo_lattice(&a));
    }
    CHECK_OK(sphgas_set_threads(a, 1));
    CHECK_OK(sphgas_advance_to(a, t1, NULL));
    CHECK_OK(sphgas_checkpoint_save(a, path));
    saved_at = sphgas_step_count(a);
    CHECK_OK(sphgas_advance_to(a, t2, NULL));
    CHECK(sphgas_step_count(a) > saved_at);

    CHECK_OK(sphgas_checkpoint_restore(path, &b));
    CHECK(b != NULL && sphgas_time(b) == t1);
    CHECK(sphgas_dimension(b) == sphgas_dimension(a));
    CHECK_OK(sphgas_set_threads(b, 2));
    if (halo) {
        CHECK_STATUS(sphgas_step(b, NULL), SPHGAS_ERROR_NOT_READY);
        CHECK_MESSAGE("external acceleration");
        CHECK(sphgas_time(b) == t1);
        CHECK_OK(sphgas_set_halo(b, 1.0, 0.3708, 1.0, 1.0, centre));
    }
    CHECK_OK(sphgas_advance_to(b, t2, NULL));
    CHECK_SUB(identical(a, b));
    /* The configuration of a restored simulation is frozen. */
    CHECK_STATUS(sphgas_set_gamma(b, 1.4), SPHGAS_ERROR_INVALID_ARGUMENT);
    sphgas_destroy(a);
    sphgas_destroy(b);
    return 0;
}

/* Refusals: NULL arguments, a missing file, a truncated one; `*out` is
 * left alone. `path` holds a good checkpoint of `scene_path` afterwards. */
int ctest_checkpoint_refusals(const char *scene_path, const char *path) {
    SphgasSim *sim = NULL, *out = (SphgasSim *)&sim;
    FILE *f;
    long size;
    char *bytes;
    CHECK_OK(sphgas_create_from_scene_file(scene_path, &sim));
    CHECK_STATUS(sphgas_checkpoint_save(NULL, path), SPHGAS_ERROR_NULL_POINTER);
    CHECK_STATUS(sphgas_checkpoint_save(sim, NULL), SPHGAS_ERROR_NULL_POINTER);
    CHECK_MESSAGE("path");
    CHECK_STATUS(sphgas_checkpoint_save(sim, "/no/such/directory/x.ckpt"), SPHGAS_ERROR_IO);
    CHECK_MESSAGE("/no/such/directory/x.ckpt");
    CHECK_STATUS(sphgas_checkpoint_restore(path, NULL), SPHGAS_ERROR_NULL_POINTER);
    CHECK_STATUS(sphgas_checkpoint_restore(NULL, &out), SPHGAS_ERROR_NULL_POINTER);
    CHECK_STATUS(sphgas_checkpoint_restore("/no/such.ckpt", &out), SPHGAS_ERROR_IO);
    CHECK_MESSAGE("/no/such.ckpt");
    CHECK(out == (SphgasSim *)&sim);

    /* Saving prepares: a fresh simulation can be checkpointed. */
    CHECK_OK(sphgas_checkpoint_save(sim, path));
    sphgas_destroy(sim);
    f = fopen(path, "rb");
    CHECK(f != NULL);
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    bytes = malloc((size_t)size);
    CHECK(bytes != NULL && fread(bytes, 1, (size_t)size, f) == (size_t)size);
    fclose(f);
    f = fopen(path, "wb");
    CHECK(f != NULL && fwrite(bytes, 1, (size_t)size / 2, f) == (size_t)size / 2);
    fclose(f);
    CHECK_STATUS(sphgas_checkpoint_restore(path, &out), SPHGAS_ERROR_IO);
    CHECK_MESSAGE("truncated");
    CHECK(out == (SphgasSim *)&sim);
    f = fopen(path, "wb");
    CHECK(f != NULL && fwrite(bytes, 1, (size_t)size, f) == (size_t)size);
    fclose(f);
    free(bytes);
    CHECK_OK(sphgas_checkpoint_restore(path, &out));
    CHECK(sphgas_time(out) == 0.0 && sphgas_particle_count(out) > 0);
    sphgas_destroy(out);
    return 0;
}
