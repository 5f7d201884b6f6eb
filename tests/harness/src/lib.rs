//! `aqwa-harness`: an AQWA stand-in that loads a `USER_FORCE` shared library and drives a
//! Cummins-equation model of a moored ship with it.
//!
//! * [`host`] — loads any `USER_FORCE` library (`.so` or `.dll`) and calls it with AQWA's exact sequence.
//! * [`hydro`], [`waves`], [`solver`] — the hydrodynamic database, JONSWAP waves and the Cummins
//!   solver (helper "hydro").
//! * [`locate`] — where our plugin and the shipped `fis/` folder are found.
//! * [`plugin_adapter`] — what the harness knows about our plugin: its environment variables,
//!   I_CONTROL conventions, log files and the `fuzzymoor validate` checks before a run.
//! * [`outputs`] — the output folder: the names a run writes, clearing an earlier run's.
//! * [`server_client`] — the same calls through AQWA's socket protocol to `fuzzymoor serve`.
//! * [`environment`] — wind (Isherwood, NPD gusts) and current (UFC 4-159-03) loads.
//! * [`moorings`] — conventional mooring lines (HMPE), SUC2500H fenders, the free-mode restraint.
//! * [`study`] — grids of sea states × seeds, one process per job, `study.json` and `report.md`.

pub mod case;
pub mod environment;
pub mod host;
pub mod hydro;
pub mod locate;
pub mod moorings;
pub mod outputs;
pub mod plugin_adapter;
pub mod quay;
pub mod report;
pub mod run;
pub mod server_client;
pub mod solver;
pub mod study;
pub mod threads;
pub mod waves;
