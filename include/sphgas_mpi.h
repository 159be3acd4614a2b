/*
 * sphgas_mpi.h: a sphgas simulation across the ranks of an MPI
 * communicator (the crate sphgas-mpi, mpi/). Written by hand beside the
 * cbindgen-generated sphgas.h: two functions, whose Rust side is
 * mpi/src/ffi.rs (their doc comments are this text).
 *
 * Link libsphgas_mpi (it carries every sphgas_ function too) instead of
 * libsphgas, and your MPI:
 *   mpicc host.c -Iinclude -Ltarget/release -lsphgas_mpi -o host
 */
#ifndef SPHGAS_MPI_H
#define SPHGAS_MPI_H

#include "sphgas.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A communicator as Fortran passes it (MPI_Fint: int in Open MPI and
 * MPICH). A C host passes MPI_Comm_c2f(comm). */
typedef int SphgasMpiFint;

/**
 * Create an empty simulation of `dimension` 1, 2 or 3 that is this rank's
 * part of one simulation across the ranks of `comm`, and store it in
 * `*out` (written only on success; free it with sphgas_destroy() before
 * MPI_Finalize). MPI must be initialised; the library works on its own
 * duplicate of `comm`.
 *
 * Configure it with the ordinary sphgas_ calls, the same on every rank,
 * and add this rank's particles (any share of the gas: each rank its own,
 * or one rank all of them). The first step or sphgas_prepare() gives
 * every rank's particles ids in rank order (rank 0's first, in the order
 * added, then rank 1's, ...), splits the gas across the ranks by
 * orthogonal recursive bisection (by count, with reductions), and sends
 * each particle to the rank whose region holds it (one all-to-all; the
 * particles beside wall and flow sides go to every rank, which makes
 * their boundary particles from them and then drops those it does not
 * own), so no rank holds more than its share. From then on each rank
 * holds the particles in its region: particle counts, fields, ids, totals and
 * snapshots are this rank's own (sum them with MPI for the whole).
 * Particles cannot be added after that. sphgas_checkpoint_save() on it is
 * collective and writes this rank's part to this rank's path (put the rank
 * in the name); sphgas_mpi_checkpoint_restore() resumes it.
 *
 * Collective: every rank calls this, sphgas_prepare(), the stepping calls
 * and sphgas_destroy() together. A rank whose step fails stops every other
 * rank's step with its status and message (::SPHGAS_ERROR_UNSTABLE for an
 * unstable step, say; "part k of the run stopped: ..."); each keeps the
 * state before the step. A rank that
 * steps from another thread than the one that initialised MPI must have
 * asked for at least MPI_THREAD_SERIALIZED. A NULL `out` or a bad
 * `dimension` on any rank is refused on every rank with
 * ::SPHGAS_ERROR_INVALID_ARGUMENT (checked after the collective duplicate
 * of `comm`, then agreed; the other ranks' message is "part k of the run
 * stopped: ..."), so no rank waits for one that left.
 */
SphgasStatus sphgas_mpi_create(uint32_t dimension, SphgasMpiFint comm, struct SphgasSim **out);

/**
 * Resume this rank's part of a run across the ranks of `comm` from the
 * file at `path` (NUL-terminated UTF-8) that sphgas_checkpoint_save()
 * wrote on this rank of a simulation of sphgas_mpi_create(), and store it
 * in `*out` (written only on success). Collective: every rank of a
 * communicator of as many ranks as wrote the files calls it with its own
 * file. The simulation continues bit for bit as the saved one would have
 * (the regions, after any rebalancing, are in the files). A rank whose
 * file cannot be read, is not a part checkpoint, or was written by
 * another rank or on another number of ranks makes every rank fail with
 * its message (::SPHGAS_ERROR_IO; "part k of the run stopped: ..." on the
 * others). If the saved simulation had an external acceleration, set it
 * again before stepping (as after sphgas_checkpoint_restore()).
 */
SphgasStatus sphgas_mpi_checkpoint_restore(SphgasMpiFint comm, const char *path,
                                           struct SphgasSim **out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SPHGAS_MPI_H */
