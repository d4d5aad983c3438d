//! Output: films to files (ARCHITECTURE.md, layer 3).

pub mod aov;
pub mod caption;
pub mod image;
pub mod memory;
pub mod movie;
pub mod plot;
pub mod sequence;
pub mod sheet;
pub mod text;
