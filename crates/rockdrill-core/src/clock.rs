//! The wall clock of a run's time limit: std's, except in the browser (wasm32-unknown-unknown),
//! where `std::time::Instant::now` panics and web-time reads `performance.now()` instead.

#[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
pub(crate) use std::time::Instant;
#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
pub(crate) use web_time::Instant;
