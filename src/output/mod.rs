//! Output: films to files (ARCHITECTURE.md, layer 3).

pub mod image;
pub mod sequence;
