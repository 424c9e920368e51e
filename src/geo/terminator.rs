//! The night side of the Earth, and its twilight bands, as polygons.
//!
//! Night below a Sun elevation h (0° for the terminator, −6°, −12° and −18° for
//! the ends of civil, nautical and astronomical twilight) is the set of points
//! of the WGS84 surface whose local vertical makes more than 90° − h with the
//! direction to the Sun's centre. For a Sun at infinity that is exactly the
//! access area ([`crate::geo::footprint`]) of the anti-solar direction for an
//! elevation mask of −h: the same ellipsoid solver, with its pole and
//! antimeridian handling, gives the polygons, with the dark pole inside them.
//! The Sun's parallax (8.8″ at 1 au, for its true distance) is taken off the
//! mask, so that the vertices see the Sun's centre at h to 1e-4° (1e-5° measured).

use crate::frames::{Earth, Vector};
use crate::geo::footprint::{Footprint, footprint};

/// A distance standing for infinity along the anti-solar direction, km
/// (a thousand astronomical units).
const FAR_KM: f64 = 1.496e11;

/// The region of the WGS84 surface where the Sun's centre, at `sun_ecef_km`
/// (geocentric, Earth-fixed), stands below `sun_elevation_deg` (in [−90, 0]),
/// from `points` azimuths around the anti-solar point (at least 3). Its
/// `subpoint` is the anti-solar point and its `pole` the dark pole, if the
/// region holds one.
///
/// # Example
/// ```
/// use satrack::{frames::Vector, geo::terminator::night};
/// // The June solstice: the Sun over 23.44°N, the south pole in the dark.
/// let (dec, ra) = (23.44f64.to_radians(), 0.0f64);
/// let sun = Vector::new(dec.cos() * ra.cos(), dec.cos() * ra.sin(), dec.sin()) * 1.52e8;
/// let area = night(&sun, 0.0, 256);
/// assert_eq!(area.pole, Some(-1));
/// ```
pub fn night(sun_ecef_km: &Vector, sun_elevation_deg: f64, points: usize) -> Footprint {
    let distance_km = sun_ecef_km.norm();
    let direction = sun_ecef_km / distance_km;
    let h = sun_elevation_deg.to_radians();
    // The Sun's centre seen from the surface stands lower than the direction
    // to it from the Earth's centre by its parallax, R cos h / d.
    let parallax_deg = (crate::constants::EARTH_RADIUS_KM * h.cos() / distance_km).to_degrees();
    footprint(&(-direction * FAR_KM), Earth::Wgs84, -sun_elevation_deg - parallax_deg, points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Site;

    fn sun_at(dec_deg: f64, ra_deg: f64, distance_km: f64) -> Vector {
        let (dec, ra) = (dec_deg.to_radians(), ra_deg.to_radians());
        Vector::new(dec.cos() * ra.cos(), dec.cos() * ra.sin(), dec.sin()) * distance_km
    }

    #[test]
    fn vertices_see_the_sun_at_the_elevation_claimed_and_the_dark_pole_is_inside() {
        let mut checked = 0;
        for (dec, ra) in [(23.44, 30.0), (-23.44, -170.0), (10.0, 179.9), (-5.0, -90.0), (0.5, 0.0)] {
            for distance in [1.471e8, 1.521e8] {
                let sun = sun_at(dec, ra, distance);
                for h in [0.0, -6.0, -12.0, -18.0] {
                    let area = night(&sun, h, 256);
                    for vertex in &area.boundary {
                        let site = Site::new(Earth::Wgs84, vertex[1], vertex[0], 0.0);
                        let elevation = site.look_angles(&sun, &Vector::zeros()).elevation_deg;
                        assert!((elevation - h).abs() < 1e-4, "dec {dec} h {h}: {elevation} at {vertex:?}");
                        checked += 1;
                    }
                    // The pole the Sun's declination turns away is dark through
                    // the whole day once the Sun is further from the equator
                    // than the band's depth.
                    if dec.abs() > -h + 1.0 {
                        assert_eq!(area.pole, Some(if dec > 0.0 { -1 } else { 1 }), "dec {dec} h {h}");
                    }
                    assert!(!area.polygons.is_empty());
                }
            }
        }
        assert!(checked >= 5 * 2 * 4 * 256, "{checked} vertices");
    }
}
