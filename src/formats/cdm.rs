//! CCSDS Conjunction Data Messages (CCSDS 508.0-B-1, CDM version 1.0) in
//! KVN: one message per conjunction, concatenated.
//!
//! A CDM's `REF_FRAME` is EME2000, GCRF or ITRF; SGP4's states are TEME, so
//! each object's state is given in ITRF: TEME turned by Greenwich mean
//! sidereal time (IAU 1982) at UT1 and by the polar motion of the IERS series
//! (Vallado et al. 2006). Under [`EarthOrientation::None`] UT1 = UTC and the
//! pole is not moved (the pseudo-Earth-fixed frame). A `COMMENT` says which,
//! and how the series' values were found (measured, predicted, extrapolated). The relative position and
//! velocity are in the primary's radial, transverse (in-track), normal
//! (cross-track) frame from its TEME state, as the JSON's `miss_ric_km`.
//! The covariances are the assumed ones of the request, diagonal in each
//! object's own RTN frame; the velocity terms, which a screening from
//! element sets does not estimate, are zero. Units are the standard's:
//! metres, metres per second and square metres, the states in km and km/s.

use std::io::{self, Write};

use super::oem::{ascii, keyword};
use super::{push_display, push_f64};
use crate::conjunction::{Assessment, Assumptions, Party};
use crate::frames::{EarthOrientation, EarthRotation};
use crate::time::Instant;

/// Writes one CDM per assessment, made at `created`, the states in the
/// Earth-fixed frame of `orientation`.
///
/// # Errors
/// `out`'s.
pub fn conjunctions<'a>(
    out: &mut dyn Write,
    created: Instant,
    assumptions: &Assumptions,
    orientation: EarthOrientation,
    assessments: impl Iterator<Item = &'a Assessment>,
) -> io::Result<()> {
    let mut text = Vec::with_capacity(4096);
    for (n, assessment) in assessments.enumerate() {
        text.clear();
        if n > 0 {
            text.push(b'\n');
        }
        message(&mut text, created, assumptions, orientation, assessment);
        out.write_all(&text)?;
    }
    Ok(())
}

fn message(
    text: &mut Vec<u8>,
    created: Instant,
    assumptions: &Assumptions,
    orientation: EarthOrientation,
    a: &Assessment,
) {
    text.extend_from_slice(b"CCSDS_CDM_VERS = 1.0\n");
    text.extend_from_slice(b"COMMENT Screened by satrack from SGP4 element sets; covariances assumed, not estimated\n");
    keyword(text, "CREATION_DATE", |t| epoch(t, created));
    text.extend_from_slice(b"ORIGINATOR = SATRACK\n");
    keyword(text, "MESSAGE_ID", |t| {
        push_display(t, format_args!("SATRACK_{}_{}_", a.primary.norad_id, a.secondary.norad_id));
        t.extend(a.tca.to_rfc3339_tenth_millis().bytes().filter(u8::is_ascii_digit));
    });
    keyword(text, "TCA", |t| epoch(t, a.tca));
    quantity(text, "MISS_DISTANCE", a.miss_km * 1e3, "m");
    quantity(text, "RELATIVE_SPEED", a.relative_speed_km_s * 1e3, "m/s");
    for (axis, value) in ["R", "T", "N"].iter().zip(a.miss_ric_km.iter()) {
        quantity(text, &format!("RELATIVE_POSITION_{axis}"), value * 1e3, "m");
    }
    for (axis, value) in ["R", "T", "N"].iter().zip(a.relative_velocity_ric_km_s.iter()) {
        quantity(text, &format!("RELATIVE_VELOCITY_{axis}"), value * 1e3, "m/s");
    }
    if a.probability.is_finite() {
        keyword(text, "COLLISION_PROBABILITY", |t| push_f64(t, a.probability));
        text.extend_from_slice(b"COLLISION_PROBABILITY_METHOD = FOSTER-1992\n");
    }
    for (name, party) in [("OBJECT1", &a.primary), ("OBJECT2", &a.secondary)] {
        let eop = matches!(orientation, EarthOrientation::Iers(_)).then(|| orientation.at(a.tca).status);
        object(text, name, party, &EarthRotation::at(a.tca, orientation), eop, assumptions);
    }
}

fn object(
    text: &mut Vec<u8>,
    name: &str,
    party: &Party,
    rotation: &EarthRotation,
    eop: Option<crate::eop::EopStatus>,
    assumptions: &Assumptions,
) {
    keyword(text, "OBJECT", |t| t.extend_from_slice(name.as_bytes()));
    keyword(text, "OBJECT_DESIGNATOR", |t| push_display(t, party.norad_id));
    text.extend_from_slice(b"CATALOG_NAME = SATCAT\n");
    keyword(text, "OBJECT_NAME", |t| ascii(t, party.name.as_deref().unwrap_or("")));
    keyword(text, "INTERNATIONAL_DESIGNATOR", |t| ascii(t, party.designator.as_deref().unwrap_or("")));
    text.extend_from_slice(b"EPHEMERIS_NAME = NONE\nCOVARIANCE_METHOD = DEFAULT\nMANEUVERABLE = N/A\n");
    text.extend_from_slice(b"REF_FRAME = ITRF\n");
    match eop {
        Some(status) => {
            text.extend_from_slice(b"COMMENT State: SGP4's TEME rotated by GMST (IAU 1982) at UT1 and the IERS polar motion (EOP ");
            text.extend_from_slice(status.name().as_bytes());
            text.extend_from_slice(b")\n");
        }
        None => text.extend_from_slice(
            b"COMMENT State: SGP4's TEME rotated by GMST (IAU 1982), UT1 = UTC, polar motion neglected (pseudo-Earth-fixed)\n",
        ),
    }
    let (position, velocity) = rotation.teme_to_ecef(&party.state.position_km, &party.state.velocity_km_s);
    for (axis, value) in ["X", "Y", "Z"].iter().zip(position.iter()) {
        quantity(text, axis, *value, "km");
    }
    for (axis, value) in ["X_DOT", "Y_DOT", "Z_DOT"].iter().zip(velocity.iter()) {
        quantity(text, axis, *value, "km/s");
    }
    text.extend_from_slice(b"COMMENT Covariance assumed: 1-sigma position errors in RTN, velocity terms zero\n");
    let [r, t, n] = assumptions.sigma_ric_km.map(|s| (s * 1e3).powi(2));
    let terms: [(&str, f64, &str); 21] = [
        ("CR_R", r, "m**2"),
        ("CT_R", 0.0, "m**2"),
        ("CT_T", t, "m**2"),
        ("CN_R", 0.0, "m**2"),
        ("CN_T", 0.0, "m**2"),
        ("CN_N", n, "m**2"),
        ("CRDOT_R", 0.0, "m**2/s"),
        ("CRDOT_T", 0.0, "m**2/s"),
        ("CRDOT_N", 0.0, "m**2/s"),
        ("CRDOT_RDOT", 0.0, "m**2/s**2"),
        ("CTDOT_R", 0.0, "m**2/s"),
        ("CTDOT_T", 0.0, "m**2/s"),
        ("CTDOT_N", 0.0, "m**2/s"),
        ("CTDOT_RDOT", 0.0, "m**2/s**2"),
        ("CTDOT_TDOT", 0.0, "m**2/s**2"),
        ("CNDOT_R", 0.0, "m**2/s"),
        ("CNDOT_T", 0.0, "m**2/s"),
        ("CNDOT_N", 0.0, "m**2/s"),
        ("CNDOT_RDOT", 0.0, "m**2/s**2"),
        ("CNDOT_TDOT", 0.0, "m**2/s**2"),
        ("CNDOT_NDOT", 0.0, "m**2/s**2"),
    ];
    for (name, value, unit) in terms {
        quantity(text, name, value, unit);
    }
}

/// `NAME = value [unit]`.
fn quantity(text: &mut Vec<u8>, name: &str, value: f64, unit: &str) {
    keyword(text, name, |t| {
        push_f64(t, value);
        push_display(t, format_args!(" [{unit}]"));
    });
}

/// `time` to 0.1 ms, as the JSON's TCA, without its `Z` (CCSDS ASCII time
/// code A, UTC).
fn epoch(text: &mut Vec<u8>, time: Instant) {
    let written = time.to_rfc3339_tenth_millis();
    text.extend_from_slice(written.strip_suffix('Z').unwrap_or(&written).as_bytes());
}
