/* A C host of sphgas across MPI ranks: the shock tube of sod.c split over
 * the ranks of MPI_COMM_WORLD, each rank adding its own share of the
 * particles, checked against one process on rank 0.
 *
 *   mpicc mpi_tube.c -Iinclude target/release/libsphgas_mpi.a \
 *       -lgcc_s -lutil -lrt -lpthread -lm -ldl -o mpi_tube
 *   mpirun -np 2 ./mpi_tube
 *
 * or against the shared library (soname libsphgas_mpi.so.1), from a folder
 * that has the soname's link to it:
 *
 *   ln -s libsphgas_mpi.so target/release/libsphgas_mpi.so.1
 *   mpicc mpi_tube.c -Iinclude -Ltarget/release -lsphgas_mpi -lm \
 *       -Wl,-rpath,$PWD/target/release -o mpi_tube
 *
 * Each rank adds a contiguous quarter, half, ... of the 400 particles, so
 * the ids (given in rank order) are one process's. After t = 0.1 the ranks'
 * own particles (ids and density) are gathered on rank 0 and compared by id
 * with the same tube run there in one process. Prints one line; exits 1 if
 * any density differs by more than 1e-10 (relative) or a particle is
 * missing.
 *
 * With a folder as its argument (./mpi_tube DIR) every rank also saves its
 * part at t = 0.05 (sphgas_checkpoint_save, DIR/tube-rank-R.ckpt), and
 * after t = 0.1 resumes it (sphgas_mpi_checkpoint_restore), steps it to
 * t = 0.1 again and checks it ends with the same bytes: a second line;
 * exit 1 if any rank's ids or densities differ. */
#include <mpi.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sphgas_mpi.h>

enum { N = 400 };
static const double GAMMA = 5.0 / 3.0, T_HALF = 0.05, T_END = 0.1;

static void check(SphgasStatus status, const char *what) {
    if (status != SPHGAS_OK) {
        fprintf(stderr, "mpi_tube: %s failed: %s: %s\n", what, sphgas_status_string(status),
                sphgas_last_error_message());
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
}

/* The tube's configuration (the same on every rank) and particles
 * [first, last) of it. */
static void tube(SphgasSim *sim, size_t first, size_t last) {
    const double lo[1] = {-0.5}, hi[1] = {0.5}, dx = 1.0 / N;
    static double x[N], m[N], rho[N], e[N];
    size_t i;
    check(sphgas_set_domain(sim, lo, hi), "sphgas_set_domain");
    check(sphgas_set_gamma(sim, GAMMA), "sphgas_set_gamma");
    check(sphgas_set_boundary(sim, 0, SPHGAS_SIDE_LOW, SPHGAS_BOUNDARY_MORRIS_WALL, NULL), "low wall");
    check(sphgas_set_boundary(sim, 0, SPHGAS_SIDE_HIGH, SPHGAS_BOUNDARY_MORRIS_WALL, NULL), "high wall");
    check(sphgas_set_threads(sim, 1), "sphgas_set_threads");
    for (i = 0; i < N; i++) {
        double p = i < N / 2 ? 1.0 : 0.1;
        x[i] = -0.5 + (i + 0.5) * dx;
        m[i] = dx;
        rho[i] = 1.0;
        e[i] = p / ((GAMMA - 1.0) * rho[i]);
    }
    check(sphgas_add_particles(sim, last - first, x + first, NULL, m + first, rho + first,
                               e + first),
          "sphgas_add_particles");
}

int main(int argc, char **argv) {
    int rank, size, k, own, total = 0, counts[64], at[64];
    SphgasSim *sim = NULL;
    SphgasStepInfo info;
    size_t n, i, len;
    uint64_t *ids, all_ids[N];
    double density[N], all_density[N];
    const double *view;
    const char *folder = argc > 1 ? argv[1] : NULL;
    char path[4096];

    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size > 64) MPI_Abort(MPI_COMM_WORLD, 2);
    check(sphgas_mpi_create(1, MPI_Comm_c2f(MPI_COMM_WORLD), &sim), "sphgas_mpi_create");
    tube(sim, (size_t)rank * N / size, (size_t)(rank + 1) * N / size);
    check(sphgas_advance_to(sim, T_HALF, &info), "sphgas_advance_to");
    if (folder) {
        snprintf(path, sizeof path, "%s/tube-rank-%d.ckpt", folder, rank);
        check(sphgas_checkpoint_save(sim, path), "sphgas_checkpoint_save");
    }
    check(sphgas_advance_to(sim, T_END, &info), "sphgas_advance_to");

    /* This rank's own particles. */
    n = sphgas_particle_count(sim);
    ids = malloc((n ? n : 1) * sizeof *ids);
    check(sphgas_read_ids(sim, ids, n), "sphgas_read_ids");
    view = sphgas_field_view(sim, SPHGAS_FIELD_DENSITY, &len);
    if (view == NULL || len != n) check(SPHGAS_ERROR_INTERNAL, "sphgas_field_view");
    own = (int)n;
    MPI_Gather(&own, 1, MPI_INT, counts, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (rank == 0)
        for (k = 0; k < size; k++) {
            at[k] = total;
            total += counts[k];
        }
    if (rank == 0 && total > N) MPI_Abort(MPI_COMM_WORLD, 1);
    MPI_Gatherv(ids, own, MPI_UINT64_T, all_ids, counts, at, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    MPI_Gatherv((void *)view, own, MPI_DOUBLE, all_density, counts, at, MPI_DOUBLE, 0,
                MPI_COMM_WORLD);

    if (folder) {
        /* The part saved at T_HALF, resumed and stepped to T_END again:
         * the same particles with the same bytes, on every rank. */
        SphgasSim *again = NULL;
        SphgasStepInfo again_info;
        size_t again_n, again_len;
        uint64_t *again_ids;
        const double *again_view;
        int differs = 0, any = 0;
        check(sphgas_mpi_checkpoint_restore(MPI_Comm_c2f(MPI_COMM_WORLD), path, &again),
              "sphgas_mpi_checkpoint_restore");
        check(sphgas_advance_to(again, T_END, &again_info), "sphgas_advance_to (resumed)");
        again_n = sphgas_particle_count(again);
        again_ids = malloc((again_n ? again_n : 1) * sizeof *again_ids);
        check(sphgas_read_ids(again, again_ids, again_n), "sphgas_read_ids (resumed)");
        again_view = sphgas_field_view(again, SPHGAS_FIELD_DENSITY, &again_len);
        differs = again_n != n || again_view == NULL || again_len != n
                  || again_info.step != info.step
                  || memcmp(again_ids, ids, n * sizeof *ids) != 0
                  || memcmp(again_view, view, n * sizeof *view) != 0;
        MPI_Allreduce(&differs, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
        if (rank == 0)
            printf("mpi_tube: resumed from t = %g on %d rank(s), at t = %g after %llu steps: %s\n",
                   T_HALF, size, again_info.time, (unsigned long long)again_info.step,
                   any ? "DIFFERENT from the run that went on" : "the same bytes as the run that went on");
        free(again_ids);
        sphgas_destroy(again);
        if (any) {
            sphgas_destroy(sim);
            MPI_Abort(MPI_COMM_WORLD, 1);
        }
    }
    free(ids);

    if (rank == 0) {
        SphgasSim *one = NULL;
        SphgasStepInfo one_info;
        uint64_t one_ids[N];
        double worst = 0;
        int seen[N] = {0}, missing = 0;
        check(sphgas_create(1, &one), "sphgas_create");
        tube(one, 0, N);
        check(sphgas_advance_to(one, T_HALF, &one_info), "sphgas_advance_to (one process)");
        check(sphgas_advance_to(one, T_END, &one_info), "sphgas_advance_to (one process)");
        check(sphgas_read_ids(one, one_ids, N), "sphgas_read_ids (one process)");
        check(sphgas_read_field(one, SPHGAS_FIELD_DENSITY, density, N), "sphgas_read_field");
        for (i = 0; i < (size_t)total; i++) {
            size_t j;
            for (j = 0; j < N && one_ids[j] != all_ids[i]; j++) {}
            if (j == N || seen[j]++) {
                missing = 1;
                continue;
            }
            worst = fmax(worst, fabs(all_density[i] - density[j]) / density[j]);
        }
        missing |= total != N;
        printf("mpi_tube: %d particles on %d rank(s), t = %g after %llu steps (one process %llu): "
               "largest density difference %.1e%s\n",
               total, size, info.time, (unsigned long long)info.step,
               (unsigned long long)one_info.step, worst, missing ? ", particles missing" : "");
        sphgas_destroy(one);
        if (missing || !(worst <= 1e-10)) {
            sphgas_destroy(sim);
            MPI_Abort(MPI_COMM_WORLD, 1);
        }
    }
    sphgas_destroy(sim);
    MPI_Finalize();
    return 0;
}
