//! What requests share: the orbit and catalog sources, observers and
//! stations, the radio fields, the answer format.

pub mod format;
pub mod radio;
pub mod source;
pub mod stations;
