! sphgas_mpi: the Fortran interface of include/sphgas_mpi.h (a sphgas
! simulation across the ranks of an MPI communicator). Use it with the
! module sphgas (include/sphgas.f90) and link libsphgas_mpi:
!
!   mpifort sphgas.f90 sphgas_mpi.f90 host.f90 -Ltarget/release -lsphgas_mpi
module sphgas_mpi
    use, intrinsic :: iso_c_binding
    implicit none

    interface
        ! See sphgas_mpi.h. `comm` is the Fortran handle (MPI_COMM_WORLD or
        ! any communicator of the host's), passed by value.
        function sphgas_mpi_create(dimension, comm, sim) result(status) bind(c, name="sphgas_mpi_create")
            import :: c_int32_t, c_int, c_ptr
            integer(c_int32_t), value :: dimension
            integer(c_int), value :: comm
            type(c_ptr), intent(out) :: sim
            integer(c_int32_t) :: status
        end function sphgas_mpi_create

        ! See sphgas_mpi.h: this rank's part saved by sphgas_checkpoint_save,
        ! resumed on as many ranks. `path` ends with c_null_char.
        function sphgas_mpi_checkpoint_restore(comm, path, sim) result(status) &
                bind(c, name="sphgas_mpi_checkpoint_restore")
            import :: c_int32_t, c_int, c_ptr, c_char
            integer(c_int), value :: comm
            character(kind=c_char), intent(in) :: path(*)
            type(c_ptr), intent(out) :: sim
            integer(c_int32_t) :: status
        end function sphgas_mpi_checkpoint_restore
    end interface
end module sphgas_mpi
