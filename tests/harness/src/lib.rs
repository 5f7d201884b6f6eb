//! `aqwa-harness`: an AQWA stand-in that loads a `USER_FORCE` shared library and drives a
//! Cummins-equation model of a moored ship with it.
