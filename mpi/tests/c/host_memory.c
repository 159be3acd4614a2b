/* Peak memory of a C host's build through sphgas_mpi_create (mpi/README.md,
 * "Memory"): a 2D strip of NX x NX particles (argument; Morris walls in x,
 * periodic y), each rank adding a contiguous share, then sphgas_prepare;
 * every rank prints its own particle count and peak resident set. */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sphgas_mpi.h>

static void check(SphgasStatus s, const char *what) {
    if (s != SPHGAS_OK) {
        fprintf(stderr, "%s: %s\n", what, sphgas_last_error_message());
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
}

int main(int argc, char **argv) {
    int rank, size;
    long nx = argc > 1 ? atol(argv[1]) : 1000, ny = nx, n = nx * ny, first, last, i, k;
    const double lo[2] = {0, 0}, hi[2] = {1, 1}, dx = 1.0 / nx;
    SphgasSim *sim;
    struct rusage ru;
    double *x, *m, *rho, *e;
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    check(sphgas_mpi_create(2, MPI_Comm_c2f(MPI_COMM_WORLD), &sim), "create");
    check(sphgas_set_domain(sim, lo, hi), "domain");
    check(sphgas_set_boundary(sim, 0, SPHGAS_SIDE_LOW, SPHGAS_BOUNDARY_MORRIS_WALL, NULL), "b");
    check(sphgas_set_boundary(sim, 0, SPHGAS_SIDE_HIGH, SPHGAS_BOUNDARY_MORRIS_WALL, NULL), "b");
    check(sphgas_set_boundary(sim, 1, SPHGAS_SIDE_LOW, SPHGAS_BOUNDARY_PERIODIC, NULL), "b");
    check(sphgas_set_boundary(sim, 1, SPHGAS_SIDE_HIGH, SPHGAS_BOUNDARY_PERIODIC, NULL), "b");
    check(sphgas_set_threads(sim, 1), "threads");
    first = rank * n / size;
    last = (rank + 1) * n / size;
    x = malloc(2 * (last - first) * sizeof *x);
    m = malloc((last - first) * sizeof *m);
    rho = malloc((last - first) * sizeof *m);
    e = malloc((last - first) * sizeof *m);
    for (i = first; i < last; i++) {
        k = i - first;
        x[2 * k] = (i % nx + 0.5) * dx;
        x[2 * k + 1] = (i / nx + 0.5) * dx;
        m[k] = dx * dx;
        rho[k] = 1.0;
        e[k] = (x[2 * k] < 0.5 ? 1.0 : 0.1) / (2.0 / 3.0);
    }
    check(sphgas_add_particles(sim, last - first, x, NULL, m, rho, e), "add");
    free(x); free(m); free(rho); free(e);
    check(sphgas_prepare(sim), "prepare");
    getrusage(RUSAGE_SELF, &ru);
    printf("rank %d of %d: %zu own particles, peak resident %.0f MB\n", rank, size,
           sphgas_particle_count(sim), ru.ru_maxrss / 1024.0);
    sphgas_destroy(sim);
    MPI_Finalize();
    return 0;
}
