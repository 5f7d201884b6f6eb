//! The MATLAB-compatible fuzzy inference engine.
