//! What requests and answers share: the orbit and catalog sources, times and
//! windows, observers and stations, lighting, the radio fields, the format,
//! the Earth orientation.

pub mod format;
pub mod header;
pub mod lighting;
pub mod observer;
pub mod orientation;
pub mod passes;
pub mod radio;
pub mod request;
pub mod source;
pub mod stations;
pub mod time;
