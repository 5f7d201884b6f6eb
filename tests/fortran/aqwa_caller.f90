! Fortran caller of USER_FORCE declared as AQWA declares it: every argument by reference
! (no VALUE), INTEGER / REAL (KIND=4), column-major arrays. bind(C, name="USER_FORCE") only
! fixes the symbol name (gfortran would append "_"); the x86-64 C convention is the one
! "system" means on this platform. Built and run by tests/abi_fortran.rs.
!
! Usage: aqwa_caller good   -- MODE 0, 2 x 300 steps (STAGE 1 and 2), MODE 99
!        aqwa_caller bad    -- MODE 0 with a broken configuration: ERRORFLAG /= 0, no crash,
!                              then MODE 1 must report 305 and MODE 99 must be benign
module aqwa_interface
  use, intrinsic :: iso_c_binding, only: c_int32_t, c_float
  implicit none
  ! The kinds AQWA uses (INTEGER*4 / REAL*4) are exactly the C-interoperable ones.
  integer, parameter :: check_i = 1 / merge(1, 0, c_int32_t == 4)
  integer, parameter :: check_r = 1 / merge(1, 0, c_float == 4)
  interface
    subroutine USER_FORCE(MODE, I_CONTROL, R_CONTROL, NSTRUC, TIME, TIMESTEP, STAGE, &
                          POSITION, VELOCITY, COG, FORCE, ADDMASS, ERRORFLAG) &
                          bind(C, name="USER_FORCE")
      ! c_int32_t and c_float are INTEGER(KIND=4) and REAL(KIND=4) with gfortran and ifort.
      import :: c_int32_t, c_float
      integer(c_int32_t) :: MODE, NSTRUC, STAGE, ERRORFLAG
      real(c_float) :: TIME, TIMESTEP
      integer(c_int32_t), dimension(100) :: I_CONTROL
      real(c_float), dimension(100) :: R_CONTROL
      real(c_float), dimension(3, NSTRUC) :: COG
      real(c_float), dimension(6, NSTRUC) :: POSITION, VELOCITY, FORCE
      real(c_float), dimension(6, 6, NSTRUC) :: ADDMASS
    end subroutine USER_FORCE
  end interface
end module aqwa_interface

program aqwa_caller
  use aqwa_interface
  implicit none
  integer(kind=4), parameter :: NS = 2
  integer(kind=4) :: mode, nstruc, stage, errorflag, i_control(100), n, nfail
  real(kind=4) :: time, timestep, r_control(100)
  real(kind=4) :: position(6, NS), velocity(6, NS), cog(3, NS), force(6, NS), addmass(6, 6, NS)
  character(len=16) :: arg

  call get_command_argument(1, arg)
  nfail = 0
  nstruc = NS
  i_control = 0
  r_control = 0.0
  timestep = 0.1
  time = 0.0
  stage = 0
  ! Structure 1: a barge with no platform; structure 2: the LNG carrier holding the pads.
  cog(:, 1) = (/ 0.0, -200.0, 1.0 /)
  cog(:, 2) = (/ 0.0, 0.0, 5.96 /)
  position = 0.0
  position(1:3, 1) = cog(:, 1)
  position(1:3, 2) = cog(:, 2)
  velocity = 0.0

  mode = 0
  call reset_outputs()
  call USER_FORCE(mode, i_control, r_control, nstruc, time, timestep, stage, &
                  position, velocity, cog, force, addmass, errorflag)
  if (trim(arg) == 'bad') then
    call expect(errorflag /= 0, 'MODE 0 with a bad configuration sets ERRORFLAG')
    call expect(maxval(abs(force)) <= 0.0 .and. maxval(abs(addmass)) <= 0.0, 'outputs zeroed on error')
    print '(a,i0)', 'MODE 0 ERRORFLAG = ', errorflag
    mode = 1
    stage = 1
    call reset_outputs()
    call USER_FORCE(mode, i_control, r_control, nstruc, time, timestep, stage, &
                    position, velocity, cog, force, addmass, errorflag)
    call expect(errorflag == 305, 'MODE 1 after a failed MODE 0 gives 305')
    call expect(maxval(abs(force)) <= 0.0, 'FORCE zeroed')
    mode = 99
    call USER_FORCE(mode, i_control, r_control, nstruc, time, timestep, stage, &
                    position, velocity, cog, force, addmass, errorflag)
    call expect(errorflag == 0, 'MODE 99 benign')
  else
    call expect(errorflag == 0, 'MODE 0 ok')
    mode = 1
    do n = 0, 299
      time = 0.1 * real(n, 4)
      ! Surge 0.1 m and sway 0.25 m away from the quay on structure 2 only.
      position(1, 2) = 0.1
      position(2, 2) = -0.25
      do stage = 1, 2
        call reset_outputs()
        call USER_FORCE(mode, i_control, r_control, nstruc, time, timestep, stage, &
                        position, velocity, cog, force, addmass, errorflag)
        call expect(errorflag == 0, 'MODE 1 ok')
      end do
    end do
    print '(a,6es12.4)', 'FORCE(:,2) = ', force(:, 2)
    call expect(maxval(abs(force(:, 1))) <= 0.0, 'no force on structure 1 (column-major indexing)')
    call expect(force(2, 2) > 1.0e3, 'sway force pulls structure 2 toward the quay')
    call expect(force(1, 2) < 0.0, 'surge force restores structure 2')
    call expect(maxval(abs(addmass)) <= 0.0, 'ADDMASS zero when add_mass is off')
    mode = 99
    call USER_FORCE(mode, i_control, r_control, nstruc, time, timestep, stage, &
                    position, velocity, cog, force, addmass, errorflag)
    call expect(errorflag == 0, 'MODE 99 ok')
  end if
  if (nfail == 0) then
    print '(a)', 'fortran caller: all checks passed'
  else
    print '(a,i0,a)', 'fortran caller: ', nfail, ' checks FAILED'
    stop 1
  end if

contains

  subroutine reset_outputs()
    force = 123.0
    addmass = 123.0
    errorflag = -7
  end subroutine reset_outputs

  subroutine expect(ok, what)
    logical, intent(in) :: ok
    character(len=*), intent(in) :: what
    if (.not. ok) then
      nfail = nfail + 1
      print '(a,a,a,i0)', 'FAIL: ', what, ' (ERRORFLAG ', errorflag
    end if
  end subroutine expect
end program aqwa_caller
