/* Out of memory through the C API, as a host under `ulimit -v` meets it:
 * sphgas_add_particles() of more particles than the memory holds returns
 * SPHGAS_ERROR_OUT_OF_MEMORY with what needed how many bytes, adds none,
 * and the simulation is as before and steps on; with the memory back the
 * same call succeeds. It lowers RLIMIT_AS, so tests/c_api.rs runs it in a
 * child process. */
#include <stdint.h>
#include <stdlib.h>
#include <sys/resource.h>
#include "check.h"

static const SphgasField FIELDS[] = {
    SPHGAS_FIELD_POSITION, SPHGAS_FIELD_VELOCITY, SPHGAS_FIELD_DENSITY,
    SPHGAS_FIELD_PRESSURE, SPHGAS_FIELD_INTERNAL_ENERGY, SPHGAS_FIELD_MASS,
    SPHGAS_FIELD_SMOOTHING_LENGTH, SPHGAS_FIELD_SOUND_SPEED};
#define NFIELDS (sizeof FIELDS / sizeof FIELDS[0])

/* VmSize of /proc/self/status, in bytes (0 if it cannot be read). */
static size_t vm_size(void) {
    char line[256];
    size_t kb = 0;
    FILE *f = fopen("/proc/self/status", "r");
    if (!f) return 0;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "VmSize: %zu kB", &kb) == 1) break;
    fclose(f);
    return kb * 1024;
}

/* `n` particles of the unit box at rest: the first k^3 on the cubic
 * lattice of spacing 1/k, the rest spread by a fixed sequence. */
static void fill(size_t n, size_t k, double *x, double *m, double *rho, double *e) {
    size_t i;
    uint64_t s = 12345;
    for (i = 0; i < n; i++) {
        int a;
        for (a = 0; a < 3; a++) {
            if (i < k * k * k) {
                size_t c = a == 0 ? i % k : a == 1 ? (i / k) % k : i / (k * k);
                x[3 * i + a] = ((double)c + 0.5) / (double)k;
            } else {
                s = s * 6364136223846793005u + 1442695040888963407u;
                x[3 * i + a] = (double)(s >> 11) / 9007199254740992.0;
            }
        }
        m[i] = 1.0 / (double)(k * k * k);
        rho[i] = 1.0;
        e[i] = 2.5;
    }
}

/* A periodic 3D box of 8^3 particles, stepped; then `more` particles
 * added under a limit on the address space of what the process maps plus
 * `margin` bytes. The refusal's message is printed on stdout. */
int ctest_out_of_memory(size_t more, size_t margin) {
    SphgasSim *sim;
    const size_t k = 8, n = 8 * 8 * 8;
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    double *x = malloc(3 * more * sizeof *x), *m = malloc(more * sizeof *m);
    double *rho = malloc(more * sizeof *rho), *e = malloc(more * sizeof *e);
    double *saved[NFIELDS];
    size_t f, len[NFIELDS];
    uint32_t a;
    uint64_t steps;
    double time;
    struct rlimit old, low;
    SphgasStepInfo info;

    CHECK(more > n && x && m && rho && e);
    fill(more, k, x, m, rho, e);
    CHECK_OK(sphgas_create(3, &sim));
    CHECK_OK(sphgas_set_domain(sim, lo, hi));
    for (a = 0; a < 3; a++) {
        CHECK_OK(sphgas_set_boundary(sim, a, SPHGAS_SIDE_LOW, SPHGAS_BOUNDARY_PERIODIC, NULL));
        CHECK_OK(sphgas_set_boundary(sim, a, SPHGAS_SIDE_HIGH, SPHGAS_BOUNDARY_PERIODIC, NULL));
    }
    CHECK_OK(sphgas_add_particles(sim, n, x, NULL, m, rho, e));
    CHECK_OK(sphgas_step(sim, NULL));
    for (f = 0; f < NFIELDS; f++) {
        const double *v = sphgas_field_view(sim, FIELDS[f], &len[f]);
        CHECK(v != NULL);
        saved[f] = malloc(len[f] * sizeof(double));
        CHECK(saved[f] != NULL);
        memcpy(saved[f], v, len[f] * sizeof(double));
    }
    steps = sphgas_step_count(sim);
    time = sphgas_time(sim);

    CHECK(getrlimit(RLIMIT_AS, &old) == 0);
    low = old;
    low.rlim_cur = (rlim_t)(vm_size() + margin);
    CHECK(vm_size() > 0 && setrlimit(RLIMIT_AS, &low) == 0);
    CHECK_STATUS(sphgas_add_particles(sim, more, x, NULL, m, rho, e), SPHGAS_ERROR_OUT_OF_MEMORY);
    CHECK_MESSAGE("out of memory: the particles and their buffers need ");
    printf("refused: %s\n", sphgas_last_error_message());
    fflush(stdout);
    CHECK(strcmp(sphgas_status_string(SPHGAS_ERROR_OUT_OF_MEMORY), "out of memory") == 0);
    /* None added, nothing changed: every field as before, bit for bit. */
    CHECK(sphgas_particle_count(sim) == n);
    CHECK(sphgas_step_count(sim) == steps && sphgas_time(sim) == time);
    for (f = 0; f < NFIELDS; f++) {
        size_t l;
        const double *v = sphgas_field_view(sim, FIELDS[f], &l);
        CHECK(v != NULL && l == len[f]);
        CHECK(memcmp(v, saved[f], l * sizeof(double)) == 0);
    }
    /* Still usable under the limit. */
    CHECK_OK(sphgas_step(sim, &info));
    CHECK(info.step == steps + 1 && sphgas_particle_count(sim) == n);

    CHECK(setrlimit(RLIMIT_AS, &old) == 0);
    CHECK_OK(sphgas_add_particles(sim, more, x, NULL, m, rho, e));
    CHECK(sphgas_particle_count(sim) == n + more);
    sphgas_destroy(sim);
    for (f = 0; f < NFIELDS; f++) free(saved[f]);
    free(x);
    free(m);
    free(rho);
    free(e);
    return 0;
}
