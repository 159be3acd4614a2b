! A Fortran host of sphgas: the C example's shock tube (examples/c/sod.c),
! built by calls through the module of include/sphgas.f90.
!
!   gfortran sod.f90 $(pkg-config --cflags --libs sphgas-fortran) -o sod_f
!
! (scripts/install.sh installs sphgas.mod and libsphgas_fortran.a when it
! finds gfortran; with another compiler, compile include/sphgas.f90 with
! this file: gfortran sphgas.f90 sod.f90 $(pkg-config --libs sphgas)).
! Prints the same line as the C example.
program sod
    use, intrinsic :: iso_c_binding
    use sphgas
    implicit none
    integer, parameter :: n = 400
    real(c_double), parameter :: gamma = 5.0_c_double / 3.0_c_double
    real(c_double) :: x(1, n), m(n), rho(n), e(n), lo(1), hi(1), dx, p
    real(c_double), pointer :: density(:)
    type(c_ptr) :: sim, view
    type(sphgas_step_info) :: info
    type(sphgas_totals_t) :: totals
    integer(c_size_t) :: len
    integer :: i

    if (sphgas_abi_version() /= SPHGAS_HEADER_ABI_VERSION) stop "ABI mismatch"
    call check(sphgas_create(1_c_int32_t, sim), "sphgas_create")
    lo = -0.5_c_double
    hi = 0.5_c_double
    call check(sphgas_set_domain(sim, lo, hi), "sphgas_set_domain")
    call check(sphgas_set_gamma(sim, gamma), "sphgas_set_gamma")
    call check(sphgas_set_boundary(sim, 0_c_int32_t, SPHGAS_SIDE_LOW, SPHGAS_BOUNDARY_MORRIS_WALL, &
        c_null_ptr), "low wall")
    call check(sphgas_set_boundary(sim, 0_c_int32_t, SPHGAS_SIDE_HIGH, SPHGAS_BOUNDARY_MORRIS_WALL, &
        c_null_ptr), "high wall")
    dx = 1.0_c_double / n
    do i = 1, n
        p = merge(1.0_c_double, 0.1_c_double, i <= n / 2)
        x(1, i) = -0.5_c_double + (real(i - 1, c_double) + 0.5_c_double) * dx  ! x(dimension, n)
        m(i) = 1.0_c_double * dx
        rho(i) = 1.0_c_double
        e(i) = p / ((gamma - 1.0_c_double) * rho(i))
    end do
    call check(sphgas_add_particles(sim, int(n, c_size_t), x, c_null_ptr, m, rho, e), &
        "sphgas_add_particles")
    call check(sphgas_advance_to(sim, 0.1_c_double, info), "sphgas_advance_to")

    ! A borrowed view, valid until the next call that changes sim.
    view = sphgas_field_view(sim, SPHGAS_FIELD_DENSITY, len)
    if (.not. c_associated(view)) call check(SPHGAS_ERROR_INTERNAL, "sphgas_field_view")
    call c_f_pointer(view, density, [len])
    call check(sphgas_totals(sim, totals), "sphgas_totals")
    write (*, '(a, f8.6, a, i0, a, i0, a, f8.6, a, f8.6)') "sod: t = ", sphgas_time(sim), &
        " steps = ", info%step, " particles = ", sphgas_particle_count(sim), &
        " mass = ", totals%mass, " max density = ", maxval(density)
    call sphgas_destroy(sim)

contains

    subroutine check(status, what)
        integer(c_int32_t), intent(in) :: status
        character(len=*), intent(in) :: what
        if (status /= SPHGAS_OK) then
            write (*, '(5a)') "sod: ", what, " failed: ", &
                sphgas_string(sphgas_status_string(status)), ": " // sphgas_string(sphgas_last_error_message())
            stop 1
        end if
    end subroutine check
end program sod
