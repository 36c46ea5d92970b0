//! Numbers in physics messages: a sane precision, never a 300-digit expansion. The formatters
//! are the crate's one set ([`crate::units::num`]); physics messages use these two.

pub use crate::units::num::{Fixed, Sig};
