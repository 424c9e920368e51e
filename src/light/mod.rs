//! Light and shadow: where the Sun and the Moon are, what of the Sun a
//! satellite sees, when it is eclipsed, how bright it looks, and where on the
//! ground it is night.
//!
//! * [`sky`]: the apparent Sun and Moon in TEME (Meeus' series), with distance,
//!   right ascension and declination of date.
//! * [`shadow`]: the Earth's conical umbra and penumbra, and the sunlit
//!   fraction of the solar disc a satellite sees.
//! * [`eclipse`]: entries into and exits from the Earth's penumbra and umbra.
//! * [`magnitude`]: a satellite's phase angle and visual magnitude.
//! * [`terminator`]: the night side of the Earth and its twilight bands.

pub mod eclipse;
pub mod magnitude;
pub mod shadow;
pub mod sky;
pub mod terminator;
