/* A C host of sphgas: the seed paper's 1D shock tube built by calls.
 *
 *   cc sod.c $(pkg-config --cflags --libs sphgas) -o sod && ./sod
 *
 * 400 gas particles in [-0.5, 0.5] between Morris walls, density 1,
 * pressure 1 | 0.1 (x < 0 | x > 0), gamma = 5/3, advanced to t = 0.1.
 * Prints one line: time, steps, particles, total mass, largest density. */
#include <stdio.h>
#include <stdlib.h>
#include <sphgas.h>

/* Print the failed call and the library's message, and stop. */
static void check(SphgasStatus status, const char *what) {
    if (status != SPHGAS_OK) {
        fprintf(stderr, "sod: %s failed: %s: %s\n", what, sphgas_status_string(status),
                sphgas_last_error_message());
        exit(1);
    }
}

int main(void) {
    enum { N = 400 };
    const double gamma = 5.0 / 3.0, lo[1] = {-0.5}, hi[1] = {0.5};
    double x[N], m[N], rho[N], e[N];
    SphgasSim *sim = NULL;
    SphgasStepInfo info;
    SphgasTotals totals;
    const double *density;
    double max_density = 0;
    size_t n, i;

    if (sphgas_abi_version() != SPHGAS_ABI_VERSION) {
        fprintf(stderr, "sod: built for ABI %d, library has %u\n", SPHGAS_ABI_VERSION,
                sphgas_abi_version());
        return 1;
    }
    check(sphgas_create(1, &sim), "sphgas_create");
    check(sphgas_set_domain(sim, lo, hi), "sphgas_set_domain");
    check(sphgas_set_gamma(sim, gamma), "sphgas_set_gamma");
    check(sphgas_set_boundary(sim, 0, SPHGAS_SIDE_LOW, SPHGAS_BOUNDARY_MORRIS_WALL, NULL), "low wall");
    check(sphgas_set_boundary(sim, 0, SPHGAS_SIDE_HIGH, SPHGAS_BOUNDARY_MORRIS_WALL, NULL), "high wall");
    for (i = 0; i < N; i++) {
        const double dx = 1.0 / N, p = i < N / 2 ? 1.0 : 0.1;
        x[i] = -0.5 + ((double)i + 0.5) * dx; /* interleaved [n][1] */
        m[i] = 1.0 * dx;
        rho[i] = 1.0;
        e[i] = p / ((gamma - 1.0) * rho[i]); /* specific internal energy */
    }
    check(sphgas_add_particles(sim, N, x, NULL, m, rho, e), "sphgas_add_particles");
    check(sphgas_advance_to(sim, 0.1, &info), "sphgas_advance_to");

    /* A borrowed view: valid until the next call that changes `sim`. */
    density = sphgas_field_view(sim, SPHGAS_FIELD_DENSITY, &n);
    if (density == NULL) check(SPHGAS_ERROR_INTERNAL, "sphgas_field_view");
    for (i = 0; i < n; i++)
        if (density[i] > max_density) max_density = density[i];
    check(sphgas_totals(sim, &totals), "sphgas_totals");
    printf("sod: t = %.6f steps = %llu particles = %zu mass = %.6f max density = %.6f\n",
           sphgas_time(sim), (unsigned long long)info.step, sphgas_particle_count(sim), totals.mass,
           max_density);
    sphgas_destroy(sim);
    return 0;
}
