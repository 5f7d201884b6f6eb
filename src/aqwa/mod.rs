//! The AQWA front-ends over the host-free core ([`crate::mooring`]): everything that knows
//! AQWA's vocabulary.
//!
//! * [`codes`] — the stable `ERRORFLAG` table and the one mapping from errors to it.
//! * [`error`] — the front-ends' errors: the core's plus AQWA's argument errors.
//! * [`overrides`] — the IUFC/RUFC cards (`I_CONTROL`, `R_CONTROL`) applied to the
//!   configuration.
//! * [`convert`] — Fortran column-major `REAL*4` arrays to and from the core's types.
//! * [`diag`] — the raw-call diagnostic log.
//! * [`selftest`] — the panic self-test.
//! * [`run`] — one AQWA run as a safe state machine over `USER_FORCE`'s arguments, shared by
//!   both front-ends.
//! * [`fallback`] — the DLL's fallback log.
//! * `dll` — the exported `USER_FORCE`: the only `unsafe` code, the process's global run and
//!   the DLL's panic boundary.
//!
//! The socket server ([`server`], with its protocol codec [`protocol`]) is the second front-end: one
//! [`run::Run`] per connection, fed with each frame's values, behind its own panic boundary
//! (a caught panic is answered by [`run::Run::panicked`]), with no `unsafe`. Core errors map to
//! `ERRORFLAG` numbers with [`codes::core_code`], front-end errors with [`codes::code`]; the
//! IUFC/RUFC cards apply with [`overrides::apply`].
//!
//! [`deck`] reads an AQWA input deck for what the plugin depends on, and [`validate`] runs
//! every MODE 0 check without AQWA (`fuzzymoor validate`).

pub mod codes;
pub mod convert;
pub mod deck;
pub mod diag;
mod dll;
pub mod error;
pub mod fallback;
pub mod overrides;
pub mod protocol;
pub mod run;
pub mod selftest;
pub mod server;
pub mod validate;
