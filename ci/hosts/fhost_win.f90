! fhost_win.f90 — a Fortran stand-in for AQWA on Windows (run under Wine in CI).
!
! AQWA's Intel Fortran calls USER_FORCE with all 13 arguments by reference, INTEGER(KIND=4) and
! REAL(KIND=4), arrays column-major (../shared/specs/aqwa-user-force.md §1.1–§1.3). This program
! declares the routine the same way — an interface without VALUE, so every argument is passed by
! reference — loads the DLL with LoadLibraryA, takes USER_FORCE with GetProcAddress and calls it
! through a procedure pointer, exactly as aqwa.exe reaches ...\aqwa\bin\winx64\user_force64.dll.
!
! Usage (same files as ci/hosts/host.c, which documents their format):
!   fhost run   DLL MOTION TRACE   drive the whole MODE 0 / MODE 1 STAGE 1,2 / MODE 99 sequence
!   fhost error DLL MOTION CODE0 CODE1
!                                  bad configuration: MODE 0 must return ERRORFLAG = CODE0, the
!                                  two following MODE 1 calls ERRORFLAG = CODE1, without a crash
! Exit status 0 on success, 1 on a failed check, 2 on a usage or I/O error.
module win32_loader
   use, intrinsic :: iso_c_binding, only: c_ptr, c_funptr, c_char, c_int32_t
   implicit none
   interface
      ! HMODULE LoadLibraryA(LPCSTR) — kernel32; x64 has a single calling convention.
      function LoadLibraryA(name) bind(C, name="LoadLibraryA") result(h)
         import :: c_ptr, c_char
         character(kind=c_char), dimension(*), intent(in) :: name
         type(c_ptr) :: h
      end function LoadLibraryA
      ! FARPROC GetProcAddress(HMODULE, LPCSTR)
      function GetProcAddress(h, name) bind(C, name="GetProcAddress") result(p)
         import :: c_ptr, c_funptr, c_char
         type(c_ptr), value :: h
         character(kind=c_char), dimension(*), intent(in) :: name
         type(c_funptr) :: p
      end function GetProcAddress
      ! DWORD GetLastError(void)
      function GetLastError() bind(C, name="GetLastError") result(e)
         import :: c_int32_t
         integer(c_int32_t) :: e
      end function GetLastError
   end interface
end module win32_loader

module aqwa_user_force
   use, intrinsic :: iso_c_binding, only: c_int32_t, c_float
   implicit none
   ! INTEGER(KIND=4) and REAL(KIND=4), as in AQWA's compiler-made interface (spec §1.1), spelled
   ! with the interoperable kind names (the program stops if they are not 4-byte kinds).
   integer, parameter :: ik = c_int32_t, rk = c_float
   ! The routine as AQWA declares it (spec §1.1). bind(C) only makes the interface usable with
   ! c_f_procpointer; without VALUE every dummy is still passed by reference, as from Intel Fortran.
   abstract interface
      subroutine user_force_t(mode, i_control, r_control, nstruc, time, timestep, stage, &
                              position, velocity, cog, force, addmass, errorflag) bind(C)
         import :: ik, rk
         integer(ik) :: mode, nstruc, stage, errorflag
         integer(ik), dimension(100) :: i_control
         real(rk), dimension(100) :: r_control
         real(rk) :: time, timestep
         real(rk), dimension(3, nstruc) :: cog
         real(rk), dimension(6, nstruc) :: position, velocity, force
         real(rk), dimension(6, 6, nstruc) :: addmass
      end subroutine user_force_t
   end interface
end module aqwa_user_force

program fhost_win
   use, intrinsic :: iso_c_binding, only: c_ptr, c_funptr, c_null_char, c_associated, &
                                          c_f_procpointer
   use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
   use win32_loader
   use aqwa_user_force
   implicit none
   ! A quiet NaN with a recognisable payload (0x7fc0dead): an element still holding it after a
   ! call was not written by the plugin (spec §6 checklist item 3).
   integer(kind=4), parameter :: garbage_bits = 2143346349
   integer(kind=4), parameter :: sentinel_flag = -7777
   procedure(user_force_t), pointer :: user_force => null()
   character(len=1024) :: cmd, dll, motion_path, trace_path
   character(len=32) :: magic
   type(c_ptr) :: handle
   type(c_funptr) :: proc
   integer :: version, ncalls, c, u, t, ios, failures, nonzero, nbad, want
   integer :: code0 = 0, code1 = 0
   character(len=32) :: arg
   integer(kind=4) :: nstruc, mode, stage, errorflag, time_bits, dt_bits
   integer(kind=4) :: i_control(100), r_bits(100)
   real(kind=4) :: r_control(100), time, timestep, fmax
   integer(kind=4), allocatable :: cog_bits(:), pos_bits(:), vel_bits(:)
   real(kind=4), allocatable :: cog(:, :), position(:, :), velocity(:, :), force(:, :), &
                                addmass(:, :, :)

   if (ik /= 4 .or. rk /= 4 .or. storage_size(0_ik) /= 32 .or. storage_size(0.0_rk) /= 32) &
      call die('INTEGER(KIND=4)/REAL(KIND=4) are not the 4-byte C kinds on this compiler')
   if (command_argument_count() < 3) call usage()
   call get_command_argument(1, cmd)
   call get_command_argument(2, dll)
   call get_command_argument(3, motion_path)
   if (trim(cmd) == 'run') then
      if (command_argument_count() /= 4) call usage()
      call get_command_argument(4, trace_path)
   else if (trim(cmd) == 'error' .and. command_argument_count() == 5) then
      call get_command_argument(4, arg)
      read (arg, *, iostat=ios) code0
      if (ios == 0) call get_command_argument(5, arg)
      if (ios == 0) read (arg, *, iostat=ios) code1
      if (ios /= 0) call usage()
   else
      call usage()
   end if

   open (newunit=u, file=trim(motion_path), status='old', action='read', iostat=ios)
   if (ios /= 0) call die('cannot open '//trim(motion_path))
   read (u, *, iostat=ios) magic, version
   if (ios /= 0 .or. magic /= 'fuzzymoor-motion' .or. version /= 1) &
      call die(trim(motion_path)//': not a fuzzymoor-motion 1 file')
   read (u, *, iostat=ios) nstruc, ncalls
   if (ios /= 0 .or. nstruc < 1 .or. ncalls < 1) call die(trim(motion_path)//': bad NSTRUC/NCALLS')
   read (u, *, iostat=ios) i_control
   if (ios == 0) read (u, *, iostat=ios) r_bits
   allocate (cog_bits(3*nstruc), pos_bits(6*nstruc), vel_bits(6*nstruc))
   if (ios == 0) read (u, *, iostat=ios) cog_bits
   if (ios /= 0) call die(trim(motion_path)//': truncated header')
   r_control = transfer(r_bits, r_control)
   allocate (cog(3, nstruc), position(6, nstruc), velocity(6, nstruc), force(6, nstruc), &
             addmass(6, 6, nstruc))
   cog = reshape(transfer(cog_bits, 1.0_4, 3*nstruc), [3, nstruc])

   handle = LoadLibraryA(trim(dll)//c_null_char)
   if (.not. c_associated(handle)) then
      write (*, '(a,i0)') 'LoadLibraryA failed: error ', GetLastError()
      stop 1
   end if
   proc = GetProcAddress(handle, 'USER_FORCE'//c_null_char)
   if (.not. c_associated(proc)) then
      write (*, '(a,i0)') 'GetProcAddress(USER_FORCE) failed: error ', GetLastError()
      stop 1
   end if
   call c_f_procpointer(proc, user_force)

   if (trim(cmd) == 'run') then
      open (newunit=t, file=trim(trace_path), status='replace', action='write', iostat=ios)
      if (ios /= 0) call die('cannot create '//trim(trace_path))
      write (t, '(a)') 'fuzzymoor-trace 1'
      write (t, '(i0,1x,i0)') nstruc, ncalls
   end if
   failures = 0
   nonzero = 0
   fmax = 0.0
   do c = 1, ncalls
      read (u, *, iostat=ios) mode, stage, time_bits, dt_bits, pos_bits, vel_bits
      if (ios /= 0) call die(trim(motion_path)//': truncated call record')
      time = transfer(time_bits, time)
      timestep = transfer(dt_bits, timestep)
      position = reshape(transfer(pos_bits, 1.0_4, 6*nstruc), [6, nstruc])
      velocity = reshape(transfer(vel_bits, 1.0_4, 6*nstruc), [6, nstruc])
      force = transfer(garbage_bits, 1.0_4)
      addmass = transfer(garbage_bits, 1.0_4)
      errorflag = sentinel_flag

      call user_force(mode, i_control, r_control, nstruc, time, timestep, stage, &
                      position, velocity, cog, force, addmass, errorflag)

      nbad = count(.not. ieee_is_finite(force)) + count(.not. ieee_is_finite(addmass))
      if (trim(cmd) == 'error') then
         want = merge(code0, code1, mode == 0)
         write (*, '(a,i0,a,i0,a,i0,a,i0,a,i0,a)') 'fhost error: MODE ', mode, ' STAGE ', &
            stage, ' with the bad configuration: ERRORFLAG ', errorflag, ' (want ', want, '), ', &
            nbad, ' bad outputs'
         if (errorflag /= want .or. nbad > 0) failures = failures + 1
         if (c == 3) exit
         cycle
      end if
      write (t, '(*(i0,1x))') mode, stage, time_bits, errorflag, transfer(force, [0_4]), &
         transfer(addmass, [0_4])
      if (errorflag /= 0 .or. nbad > 0) then
         if (failures < 10) write (*, '(a,i0,a,i0,a,i0,a,i0,a,i0,a)') 'call ', c - 1, &
            ' (MODE ', mode, ' STAGE ', stage, '): ERRORFLAG ', errorflag, ', ', nbad, &
            ' elements not written or not finite'
         failures = failures + 1
      end if
      if (mode == 1) then
         nonzero = nonzero + count(force /= 0.0 .and. ieee_is_finite(force))
         fmax = max(fmax, maxval(abs(force), mask=ieee_is_finite(force)))
      end if
   end do
   close (u)
   if (trim(cmd) == 'run') then
      close (t)
      if (nonzero == 0) then
         write (*, '(a)') 'every MODE 1 FORCE element was zero although the ship moves'
         failures = failures + 1
      end if
      write (*, '(a,i0,a,i0,a,i0,a,es14.7)') 'fhost run: ', ncalls, ' calls, ', failures, &
         ' failed, ', nonzero, ' non-zero MODE 1 force elements, max |FORCE| ', fmax
   end if
   if (failures > 0) stop 1

contains

   subroutine usage()
      write (*, '(a)') 'usage: fhost run DLL MOTION TRACE | fhost error DLL MOTION CODE0 CODE1'
      stop 2
   end subroutine usage

   subroutine die(msg)
      character(len=*), intent(in) :: msg
      write (*, '(a)') msg
      stop 2
   end subroutine die

end program fhost_win
