//! The active mooring system.
