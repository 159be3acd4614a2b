//! The C ABI of sphgas-mpi (`include/sphgas_mpi.h`, `include/sphgas_mpi.f90`):
//! [`sphgas_mpi_create`], a simulation handle that is one rank's part of a
//! run across a host's communicator. The library `libsphgas_mpi` also
//! carries every `sphgas_*` function of `libsphgas` (the same engine,
//! linked in): a host links it instead of `libsphgas`, with its MPI. The
//! only module of the crate with `extern "C"` and `unsafe`.

use crate::partition::{agree, MpiPartition};
use mpi::ffi::MPI_Comm;
use mpi::raw::FromRaw;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;
use sphgas::decomposition::{Decomposition, Reduce};
use sphgas::ffi::guard::run;
use sphgas::ffi::handle::{AnyDistribute, ResumedPart};
use sphgas::ffi::status::Failure;
use sphgas::ffi::status::FfiResult;
use sphgas::ffi::{SphgasSim, SphgasStatus, SPHGAS_ERROR_INVALID_ARGUMENT, SPHGAS_ERROR_NOT_READY};
use sphgas::io::checkpoint::CheckpointFile;
use sphgas::partition::{Distribute, Partition};
use sphgas::{Error, Result, Sim};
use std::ffi::CStr;
use std::os::raw::c_char;
use std::os::raw::c_int;
use std::path::Path;

/// A communicator as Fortran passes it (`MPI_Fint`: `int` in Open MPI and
/// MPICH). A C host passes `MPI_Comm_c2f(comm)`.
pub type SphgasMpiFint = c_int;

/// Create an empty simulation of `dimension` 1, 2 or 3 that is this
/// rank's part of one simulation across the ranks of `comm`, and store it
/// in `*out` (written only on success; free it with sphgas_destroy()
/// before MPI_Finalize). MPI must be initialised; the library works on its
/// own duplicate of `comm`.
///
/// Configure it with the ordinary sphgas_ calls, the same on every rank,
/// and add this rank's particles (any share of the gas: each rank its own,
/// or one rank all of them). The first step or sphgas_prepare() gives
/// every rank's particles ids in rank order (rank 0's first, in the order
/// added, then rank 1's, ...), splits the gas across the ranks by
/// orthogonal recursive bisection (by count, with reductions), and sends
/// each particle to the rank whose region holds it (one all-to-all; the
/// particles beside wall and flow sides go to every rank, which makes
/// their boundary particles from them and then drops those it does not
/// own), so no rank holds more than its share. From then on each rank
/// holds the particles in its region: particle counts, fields, ids,
/// totals and snapshots are this rank's own (sum them with MPI for the
/// whole). Particles cannot be added after that. sphgas_checkpoint_save()
/// on it is collective and writes this rank's part to this rank's path
/// (put the rank in the name); sphgas_mpi_checkpoint_restore() resumes it.
///
/// Collective: every rank calls this, sphgas_prepare(), the stepping calls
/// and sphgas_destroy() together. A rank whose step fails stops every
/// other rank's step with its status and message (::SPHGAS_ERROR_UNSTABLE
/// for an unstable step, say; "part k of the run stopped: ..."); each
/// keeps the state before the step. A rank
/// that steps from another thread than the one that initialised MPI must
/// have asked for at least MPI_THREAD_SERIALIZED. A NULL `out` or a bad
/// `dimension` on any rank is refused on every rank with
/// ::SPHGAS_ERROR_INVALID_ARGUMENT (checked after the collective duplicate
/// of `comm`, then agreed; the other ranks' message is "part k of the run
/// stopped: ..."), so no rank waits for one that left.
///
/// # Safety
/// `out` is NULL or writable; `comm` is a live communicator's handle.
#[no_mangle]
pub unsafe extern "C" fn sphgas_mpi_create(
    dimension: u32,
    comm: SphgasMpiFint,
    out: *mut *mut SphgasSim,
) -> SphgasStatus {
    run(|| {
        // SAFETY: the caller's promise: a live communicator's handle.
        let comm = unsafe { own_comm(comm)? };
        // The arguments checked after the collective duplicate and agreed:
        // a rank that refuses its own must not leave the others waiting.
        let local = if out.is_null() {
            Err(Error::InvalidArgument {
                name: "out".into(),
                reason: "is NULL".into(),
            })
        } else if !matches!(dimension, 1..=3) {
            Err(Error::InvalidArgument {
                name: "dimension".into(),
                reason: format!("must be 1, 2 or 3, got {dimension}"),
            })
        } else {
            Ok(())
        };
        agree(&comm, local.as_ref().err())?;
        let sim = Box::new(SphgasSim::distributed(match dimension {
            1 => AnyDistribute::D1(Box::new(MpiDistribute::new(comm))),
            2 => AnyDistribute::D2(Box::new(MpiDistribute::new(comm))),
            _ => AnyDistribute::D3(Box::new(MpiDistribute::new(comm))),
        }));
        // SAFETY: checked non-NULL above; the caller promises it writable.
        unsafe { out.write(Box::into_raw(sim)) };
        Ok(())
    })
}

/// Our own duplicate of the host's communicator `comm` (collective: every
/// rank duplicates together).
///
/// # Safety
/// `comm` is a live communicator's Fortran handle.
unsafe fn own_comm(comm: SphgasMpiFint) -> FfiResult<SimpleCommunicator> {
    if !mpi::environment::is_initialized() || mpi::environment::is_finalized() {
        return Err(Failure::not_ready(
            "MPI is not initialised (call MPI_Init first)",
        ));
    }
    // SAFETY: MPI is initialised; MPI_Comm_f2c takes any integer (an
    // invalid one gives MPI_COMM_NULL, refused below).
    let raw = unsafe { mpi::ffi::MPI_Comm_f2c(comm) };
    // SAFETY: reading an MPI constant after MPI_Init.
    if raw == unsafe { mpi::ffi::RSMPI_COMM_NULL } {
        return Err(Failure::new(
            SPHGAS_ERROR_INVALID_ARGUMENT,
            format!("communicator {comm} is MPI_COMM_NULL or not a communicator"),
        ));
    }
    let mut own: MPI_Comm = raw;
    // SAFETY: `raw` is the host's live communicator; the duplicate is
    // ours (freed when the simulation is destroyed).
    let status = unsafe { mpi::ffi::MPI_Comm_dup(raw, &mut own) };
    if status != 0 {
        return Err(Failure::new(
            SPHGAS_ERROR_NOT_READY,
            format!("MPI_Comm_dup failed with MPI error {status}"),
        ));
    }
    // SAFETY: a live intra-communicator of our own, used only here.
    Ok(unsafe { SimpleCommunicator::from_raw(own) })
}

/// Resume this rank's part of a run across the ranks of `comm` from the
/// file at `path` (NUL-terminated UTF-8) that sphgas_checkpoint_save()
/// wrote on this rank of a simulation of sphgas_mpi_create(), and store it
/// in `*out` (written only on success). Collective: every rank of a
/// communicator of as many ranks as wrote the files calls it with its own
/// file. The simulation continues bit for bit as the saved one would have
/// (the regions, after any rebalancing, are in the files). A rank whose
/// file cannot be read, is not a part checkpoint, or was written by
/// another rank or on another number of ranks makes every rank fail with
/// its message (::SPHGAS_ERROR_IO; "part k of the run stopped: ..." on the
/// others). If the saved simulation had an external acceleration, set it
/// again before stepping (as after sphgas_checkpoint_restore()).
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or writable;
/// `comm` is a live communicator's handle.
#[no_mangle]
pub unsafe extern "C" fn sphgas_mpi_checkpoint_restore(
    comm: SphgasMpiFint,
    path: *const c_char,
    out: *mut *mut SphgasSim,
) -> SphgasStatus {
    run(|| {
        // SAFETY: the caller's promise: a live communicator's handle.
        let comm = unsafe { own_comm(comm)? };
        // What this rank can check alone, then agreed: no rank goes on to
        // a collective call that another has left.
        let local = (|| -> Result<CheckpointFile> {
            if out.is_null() || path.is_null() {
                return Err(Error::InvalidArgument {
                    name: if out.is_null() { "out" } else { "path" }.into(),
                    reason: "is NULL".into(),
                });
            }
            // SAFETY: non-NULL; the caller promises a NUL-terminated string.
            let path =
                unsafe { CStr::from_ptr(path) }
                    .to_str()
                    .map_err(|e| Error::InvalidArgument {
                        name: "path".into(),
                        reason: format!("is not UTF-8: {e}"),
                    })?;
            CheckpointFile::read(Path::new(path))
        })();
        agree(&comm, local.as_ref().err())?;
        let file = local?;
        let part = comm.duplicate();
        let resumed = match file.dimension {
            1 => Sim::<1>::from_part_checkpoint_awaiting_external(&file, |sim, bytes| {
                Ok(Box::new(MpiPartition::resume(part, sim, bytes)?) as Box<dyn Partition<1>>)
            })
            .map(|r| ResumedPart::D1(Box::new(r.sim))),
            2 => Sim::<2>::from_part_checkpoint_awaiting_external(&file, |sim, bytes| {
                Ok(Box::new(MpiPartition::resume(part, sim, bytes)?) as Box<dyn Partition<2>>)
            })
            .map(|r| ResumedPart::D2(Box::new(r.sim))),
            _ => Sim::<3>::from_part_checkpoint_awaiting_external(&file, |sim, bytes| {
                Ok(Box::new(MpiPartition::resume(part, sim, bytes)?) as Box<dyn Partition<3>>)
            })
            .map(|r| ResumedPart::D3(Box::new(r.sim))),
        };
        agree(&comm, resumed.as_ref().err())?;
        let sim = Box::new(SphgasSim::resumed_part(resumed?));
        // SAFETY: checked non-NULL above; the caller promises it writable.
        unsafe { out.write(Box::into_raw(sim)) };
        Ok(())
    })
}

/// A C handle's way into the run ([`Sim::add_hosted_gas`] over the
/// handle's communicator), then the partition of [`MpiPartition::for_part`].
struct MpiDistribute<const D: usize> {
    comm: Comm,
}

/// The duplicated communicator, moved with the handle (see
/// `partition::Comm`: one thread at a time).
struct Comm(SimpleCommunicator);

// SAFETY: the handle is used by one thread at a time (the C API's calls
// on one simulation are not concurrent), never concurrently.
unsafe impl Send for Comm {}

impl<const D: usize> MpiDistribute<D> {
    fn new(comm: SimpleCommunicator) -> Self {
        MpiDistribute { comm: Comm(comm) }
    }
}

impl<const D: usize> Distribute<D> for MpiDistribute<D> {
    fn rank(&self) -> usize {
        self.comm.0.rank() as usize
    }

    fn ranks(&self) -> usize {
        self.comm.0.size() as usize
    }

    fn agree(&mut self, mine: Option<&Error>) -> Result<()> {
        agree(&self.comm.0, mine)
    }

    fn reduce(&mut self) -> &mut dyn Reduce {
        &mut self.comm
    }

    fn exchange(&mut self, send: &[f64], counts: &[usize]) -> Result<Vec<f64>> {
        let comm = &self.comm.0;
        // MPI counts and displacements are `int`s.
        let fits = |values: usize, what: &str| match values <= Count::MAX as usize {
            true => Ok(()),
            false => Err(Error::NotReady(format!(
                "{values} values {what}: more than an MPI count holds"
            ))),
        };
        agree(comm, fits(send.len(), "to send").err().as_ref())?;
        let counts: Vec<Count> = counts.iter().map(|&c| c as Count).collect();
        let mut incoming = vec![0 as Count; counts.len()];
        comm.all_to_all_into(&counts[..], &mut incoming[..]);
        let total: usize = incoming.iter().map(|&c| c as usize).sum();
        let mut held = Vec::new();
        let reserved = fits(total, "to receive").and_then(|()| {
            held.try_reserve_exact(total).map_err(|_| {
                Error::NotReady(format!(
                    "no memory for the {total} values of this rank's gas"
                ))
            })
        });
        agree(comm, reserved.as_ref().err())?;
        held.resize(total, 0.0);
        let from = crate::offsets(&counts);
        let out = mpi::datatype::Partition::new(send, &counts[..], &from[..]);
        let at = crate::offsets(&incoming);
        let mut into = mpi::datatype::PartitionMut::new(&mut held[..], &incoming[..], &at[..]);
        comm.all_to_all_varcount_into(&out, &mut into);
        Ok(held)
    }

    fn partition(
        &mut self,
        sim: &Sim<D>,
        decomposition: Decomposition<D>,
    ) -> Result<Box<dyn Partition<D>>> {
        Ok(Box::new(MpiPartition::for_part(
            &self.comm.0,
            sim,
            decomposition,
        )?))
    }
}

/// The reductions of the collective bisection over the handle's
/// communicator.
impl Reduce for Comm {
    fn sum(&mut self, values: &mut [f64]) -> Result<()> {
        crate::partition::Reduction(&self.0).sum(values)
    }

    fn min(&mut self, values: &mut [f64]) -> Result<()> {
        crate::partition::Reduction(&self.0).min(values)
    }
}
