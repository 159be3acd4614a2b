! A Fortran host of sphgas across MPI ranks: the C host's tube
! (examples/c/mpi_tube.c) on the ranks of MPI_COMM_WORLD through the
! modules of include/sphgas.f90 and include/sphgas_mpi.f90, each rank
! adding its own share of the particles. After t = 0.1 the ranks' own
! particle counts, masses and density sums are summed and compared on
! rank 0 with the same tube run there in one process.
!
!   mpifort include/sphgas.f90 include/sphgas_mpi.f90 mpi_tube.f90 \
!       target/release/libsphgas_mpi.a -lgcc_s -lutil -lrt -lpthread -lm -ldl -o mpi_tube_f
!   mpirun -np 2 ./mpi_tube_f
program mpi_tube
    use, intrinsic :: iso_c_binding
    use mpi
    use sphgas
    use sphgas_mpi
    implicit none
    integer, parameter :: n = 400
    real(c_double), parameter :: t_end = 0.1_c_double
    type(c_ptr) :: sim, one
    type(sphgas_step_info) :: info
    real(c_double) :: mine(3), all(3), whole(3)
    integer :: rank, size, ierr, first, last

    call MPI_Init(ierr)
    call MPI_Comm_rank(MPI_COMM_WORLD, rank, ierr)
    call MPI_Comm_size(MPI_COMM_WORLD, size, ierr)
    call check(sphgas_mpi_create(1_c_int32_t, int(MPI_COMM_WORLD, c_int), sim), "sphgas_mpi_create")
    first = rank * n / size + 1
    last = (rank + 1) * n / size
    call tube(sim, first, last)
    call check(sphgas_advance_to(sim, t_end, info), "sphgas_advance_to")
    call sums(sim, mine)
    call MPI_Reduce(mine, all, 3, MPI_DOUBLE_PRECISION, MPI_SUM, 0, MPI_COMM_WORLD, ierr)
    if (rank == 0) then
        call check(sphgas_create(1_c_int32_t, one), "sphgas_create")
        call tube(one, 1, n)
        call check(sphgas_advance_to(one, t_end, info), "sphgas_advance_to (one process)")
        call sums(one, whole)
        write (*, '(a, i0, a, i0, a, es8.1, a, es8.1)') "mpi_tube_f: ", nint(all(1)), &
            " particles on ", size, " rank(s); mass difference ", abs(all(2) - whole(2)), &
            ", density sum difference ", abs(all(3) - whole(3)) / whole(3)
        call sphgas_destroy(one)
        if (nint(all(1)) /= n .or. abs(all(2) - whole(2)) > 1e-12_c_double .or. &
            abs(all(3) - whole(3)) > 1e-10_c_double * whole(3)) then
            call MPI_Abort(MPI_COMM_WORLD, 1, ierr)
        end if
    end if
    call sphgas_destroy(sim)
    call MPI_Finalize(ierr)

contains

    ! The tube's configuration and its particles first..last.
    subroutine tube(s, first, last)
        type(c_ptr), intent(in) :: s
        integer, intent(in) :: first, last
        real(c_double), parameter :: gamma = 5.0_c_double / 3.0_c_double
        real(c_double) :: x(1, n), m(n), rho(n), e(n), lo(1), hi(1), dx, p
        integer :: i
        lo = -0.5_c_double
        hi = 0.5_c_double
        call check(sphgas_set_domain(s, lo, hi), "sphgas_set_domain")
        call check(sphgas_set_gamma(s, gamma), "sphgas_set_gamma")
        call check(sphgas_set_boundary(s, 0_c_int32_t, SPHGAS_SIDE_LOW, SPHGAS_BOUNDARY_MORRIS_WALL, &
            c_null_ptr), "low wall")
        call check(sphgas_set_boundary(s, 0_c_int32_t, SPHGAS_SIDE_HIGH, SPHGAS_BOUNDARY_MORRIS_WALL, &
            c_null_ptr), "high wall")
        call check(sphgas_set_threads(s, 1_c_int32_t), "sphgas_set_threads")
        dx = 1.0_c_double / n
        do i = 1, n
            p = merge(1.0_c_double, 0.1_c_double, i <= n / 2)
            x(1, i) = -0.5_c_double + (real(i - 1, c_double) + 0.5_c_double) * dx
            m(i) = dx
            rho(i) = 1.0_c_double
            e(i) = p / ((gamma - 1.0_c_double) * rho(i))
        end do
        call check(sphgas_add_particles(s, int(last - first + 1, c_size_t), x(:, first:last), &
            c_null_ptr, m(first:last), rho(first:last), e(first:last)), "sphgas_add_particles")
    end subroutine tube

    ! This simulation's own particle count, mass and density sum.
    subroutine sums(s, out)
        type(c_ptr), intent(in) :: s
        real(c_double), intent(out) :: out(3)
        real(c_double), pointer :: density(:)
        type(sphgas_totals_t) :: totals
        type(c_ptr) :: view
        integer(c_size_t) :: len
        call check(sphgas_totals(s, totals), "sphgas_totals")
        out(1) = real(sphgas_particle_count(s), c_double)
        out(2) = totals%mass
        out(3) = 0
        if (out(1) > 0) then
            view = sphgas_field_view(s, SPHGAS_FIELD_DENSITY, len)
            call c_f_pointer(view, density, [len])
            out(3) = sum(density)
        end if
    end subroutine sums

    subroutine check(status, what)
        integer(c_int32_t), intent(in) :: status
        character(len=*), intent(in) :: what
        integer :: ierr
        if (status /= SPHGAS_OK) then
            write (*, '(5a)') "mpi_tube_f: ", what, " failed: ", &
                sphgas_string(sphgas_status_string(status)), ": " // sphgas_string(sphgas_last_error_message())
            call MPI_Abort(MPI_COMM_WORLD, 1, ierr)
        end if
    end subroutine check
end program mpi_tube
