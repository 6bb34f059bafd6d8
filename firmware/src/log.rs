//! Logging: `defmt` when the `defmt` feature is on, nothing otherwise (host tests link no logger).

#[cfg(feature = "defmt")]
macro_rules! log_info { ($($t:tt)*) => { defmt::info!($($t)*) }; }
#[cfg(feature = "defmt")]
macro_rules! log_warn { ($($t:tt)*) => { defmt::warn!($($t)*) }; }

// Without a logger the arguments are still type-checked, then discarded.
#[cfg(not(feature = "defmt"))]
macro_rules! log_info { ($($t:tt)*) => { { let _ = ($($t)*); } }; }
#[cfg(not(feature = "defmt"))]
macro_rules! log_warn { ($($t:tt)*) => { { let _ = ($($t)*); } }; }

pub(crate) use {log_info as info, log_warn as warn};
