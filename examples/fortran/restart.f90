! A Fortran host that checkpoints: the seed tube from its scene file run to
! t = 0.05, saved, run on to t = 0.1; then restored from the file and run to
! t = 0.1 again. The two must agree bit for bit.
!
!   gfortran restart.f90 $(pkg-config --cflags --libs sphgas-fortran) -o restart_f
!   ./restart_f examples/scenes/sod_seed_1d.toml /tmp/tube.ckpt
program restart
    use, intrinsic :: iso_c_binding
    use sphgas
    implicit none
    character(len=4096) :: scene, file
    type(c_ptr) :: sim, back, view
    real(c_double), pointer :: a(:), b(:)
    integer(c_size_t) :: len
    integer(c_int64_t) :: steps
    type(sphgas_step_info) :: info

    call get_command_argument(1, scene)
    call get_command_argument(2, file)
    call check(sphgas_create_from_scene_file(trim(scene) // c_null_char, sim), "create")
    call check(sphgas_advance_to(sim, 0.05_c_double, info), "advance to 0.05")
    call check(sphgas_checkpoint_save(sim, trim(file) // c_null_char), "sphgas_checkpoint_save")
    call check(sphgas_advance_to(sim, 0.1_c_double, info), "advance to 0.1")

    call check(sphgas_checkpoint_restore(trim(file) // c_null_char, back), "sphgas_checkpoint_restore")
    if (sphgas_time(back) /= 0.05_c_double) stop "restored at the wrong time"
    call check(sphgas_advance_to(back, 0.1_c_double, info), "advance the restored one")

    view = sphgas_field_view(sim, SPHGAS_FIELD_DENSITY, len)
    call c_f_pointer(view, a, [len])
    view = sphgas_field_view(back, SPHGAS_FIELD_DENSITY, len)
    call c_f_pointer(view, b, [len])
    steps = sphgas_step_count(back)
    if (any(a /= b) .or. sphgas_step_count(sim) /= sphgas_step_count(back)) then
        stop "the restored run differs"
    end if
    write (*, '(a, i0, a, i0, a)') "restart: identical after ", steps, " steps, ", len, &
        " particles"
    call sphgas_destroy(sim)
    call sphgas_destroy(back)

contains

    subroutine check(status, what)
        integer(c_int32_t), intent(in) :: status
        character(len=*), intent(in) :: what
        if (status /= SPHGAS_OK) then
            write (*, '(5a)') "restart: ", what, " failed: ", &
                sphgas_string(sphgas_status_string(status)), ": " // sphgas_string(sphgas_last_error_message())
            stop 1
        end if
    end subroutine check
end program restart
