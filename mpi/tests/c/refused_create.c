/* sphgas_mpi_create refused on one rank only (tests/hosts.rs): rank 1
 * passes out = NULL, the others good arguments. Every rank must get the
 * same error back, SPHGAS_ERROR_INVALID_ARGUMENT (none may wait for the
 * others), and no handle; rank 0's message names the rank that refused. Then the same with a bad dimension
 * on the last rank. Prints "refused on every rank" on rank 0 and exits 0,
 * or exits 1. */
#include <mpi.h>
#include <stdio.h>
#include <string.h>
#include <sphgas_mpi.h>

static int refused(int bad_rank, int null_out, int rank) {
    SphgasSim *sim = NULL;
    unsigned dimension = (rank == bad_rank && !null_out) ? 4 : 1;
    SphgasSim **out = (rank == bad_rank && null_out) ? NULL : &sim;
    SphgasStatus status = sphgas_mpi_create(dimension, MPI_Comm_c2f(MPI_COMM_WORLD), out);
    int ok = status == SPHGAS_ERROR_INVALID_ARGUMENT && sim == NULL;
    if (rank == 0) {
        printf("bad rank %d (%s): %s: %s\n", bad_rank, null_out ? "NULL out" : "dimension 4",
               sphgas_status_string(status), sphgas_last_error_message());
        if (bad_rank != 0 && !strstr(sphgas_last_error_message(), "part ")) {
            ok = 0;
        }
    }
    if (sim) {
        sphgas_destroy(sim);
    }
    return ok;
}

int main(int argc, char **argv) {
    int provided, rank, size;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int ok = refused(size > 1 ? 1 : 0, 1, rank) & refused(size - 1, 0, rank);
    int all = 0;
    MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (rank == 0) {
        printf(all ? "refused on every rank\n" : "a rank was not refused\n");
    }
    MPI_Finalize();
    return all ? 0 : 1;
}
