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
/// use satrack::{frames::Vector, geo::footprint::Pole, light::terminator::night};
/// // The June solstice: the Sun over 23.44°N, the south pole in the dark.
/// let (dec, ra) = (23.44f64.to_radians(), 0.0f64);
/// let sun = Vector::new(dec.cos() * ra.cos(), dec.cos() * ra.sin(), dec.sin()) * 1.52e8;
/// let area = night(&sun, 0.0, 256);
/// assert_eq!(area.pole, Some(Pole::South));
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
    use rayon::prelude::*;

    use super::*;
    use crate::frames::{Site, position_teme_to_ecef};
    use crate::geo::LonLat;
    use crate::geo::footprint::{DENSIFY_TOLERANCE_DEG, Pole, Polygon, signed_area};
    use crate::time::Instant;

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
                        assert_eq!(
                            area.pole,
                            Some(if dec > 0.0 { Pole::South } else { Pole::North }),
                            "dec {dec} h {h}"
                        );
                    }
                    assert!(!area.polygons.is_empty());
                }
            }
        }
        assert!(checked >= 5 * 2 * 4 * 256, "{checked} vertices");
    }

    /// The Sun's apparent position, Earth-fixed, as `/v1/terminator` takes it.
    fn sun_ecef(time: Instant) -> Vector {
        position_teme_to_ecef(&crate::light::sky::sun(time).position_teme_km, time.gmst_rad())
    }

    fn at(text: &str) -> Instant {
        Instant::parse_rfc3339(text).unwrap()
    }

    /// Whether segments `ab` and `cd` share a point (crossing, touching or
    /// overlapping), by the signs of exact-enough orientations.
    fn meet(a: LonLat, b: LonLat, c: LonLat, d: LonLat) -> bool {
        let orient = |p: LonLat, q: LonLat, r: LonLat| {
            let v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
            v.partial_cmp(&0.0).unwrap() as i8
        };
        let within = |p: LonLat, q: LonLat, r: LonLat| {
            r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1])
        };
        let (d1, d2, d3, d4) = (orient(c, d, a), orient(c, d, b), orient(a, b, c), orient(a, b, d));
        if d1 * d2 < 0 && d3 * d4 < 0 {
            return true;
        }
        (d1 == 0 && within(c, d, a))
            || (d2 == 0 && within(c, d, b))
            || (d3 == 0 && within(a, b, c))
            || (d4 == 0 && within(a, b, d))
    }

    /// Every ring of every polygon closed, of four positions or more, on the
    /// map, exteriors counter-clockwise and holes clockwise; no two edges meet
    /// but neighbours of one ring at their shared vertex (so every ring is
    /// simple, holes lie apart from their exterior, and polygons apart from each
    /// other); every hole inside its exterior.
    fn assert_valid(polygons: &[Polygon], context: &str) {
        // (polygon, ring, index in ring, a, b)
        let mut edges: Vec<(usize, usize, usize, usize, LonLat, LonLat)> = Vec::new();
        for (k, polygon) in polygons.iter().enumerate() {
            assert!(!polygon.is_empty(), "{context}: a polygon without rings");
            for (r, ring) in polygon.iter().enumerate() {
                assert!(ring.len() >= 4, "{context}: ring {k}/{r} has {} positions", ring.len());
                assert_eq!(ring.first(), ring.last(), "{context}: ring {k}/{r} is open");
                for p in ring {
                    assert!(p[0].abs() <= 180.0 && p[1].abs() <= 90.0, "{context}: {p:?} is off the map");
                }
                let area = signed_area(ring);
                assert!(if r == 0 { area > 0.0 } else { area < 0.0 }, "{context}: ring {k}/{r} turns the wrong way");
                if r > 0 {
                    assert!(point_in_ring(ring[0], &polygon[0]), "{context}: hole {k}/{r} is outside its exterior");
                }
                let n = ring.len() - 1;
                edges.extend(ring.windows(2).enumerate().map(|(i, w)| (k, r, i, n, w[0], w[1])));
            }
        }
        // A sweep in longitude: only edges whose spans overlap are compared.
        edges.sort_by(|x, y| x.4[0].min(x.5[0]).total_cmp(&y.4[0].min(y.5[0])));
        let mut active: Vec<usize> = Vec::new();
        for j in 0..edges.len() {
            let (k, r, i, n, a, b) = edges[j];
            let west = a[0].min(b[0]);
            active.retain(|&e| edges[e].4[0].max(edges[e].5[0]) >= west);
            for &e in &active {
                let (k2, r2, i2, _, c, d) = edges[e];
                let neighbours = k == k2 && r == r2 && (i.abs_diff(i2) == 1 || i.abs_diff(i2) == n - 1);
                if neighbours {
                    // Neighbours share one vertex and no more: they may not fold back.
                    let shared = if b == c || b == d { b } else { a };
                    let (p, q) = (if a == shared { b } else { a }, if c == shared { d } else { c });
                    let cross = (p[0] - shared[0]) * (q[1] - shared[1]) - (p[1] - shared[1]) * (q[0] - shared[0]);
                    let dot = (p[0] - shared[0]) * (q[0] - shared[0]) + (p[1] - shared[1]) * (q[1] - shared[1]);
                    assert!(cross != 0.0 || dot < 0.0, "{context}: edges {k}/{r}/{i} and {i2} fold back at {shared:?}");
                    continue;
                }
                assert!(
                    !meet(a, b, c, d),
                    "{context}: edges {k}/{r}/{i} {a:?}-{b:?} and {k2}/{r2}/{i2} {c:?}-{d:?} meet"
                );
            }
            active.push(j);
        }
    }

    fn point_in_ring(point: LonLat, ring: &[LonLat]) -> bool {
        let mut inside = false;
        for w in ring.windows(2) {
            let (a, b) = (w[0], w[1]);
            if (a[1] > point[1]) != (b[1] > point[1]) {
                let x = a[0] + (point[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if point[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Whether `point` is in the drawn area: inside an odd number of its rings.
    fn drawn_inside(polygons: &[Polygon], point: LonLat) -> bool {
        polygons.iter().flatten().filter(|ring| point_in_ring(point, ring)).count() % 2 == 1
    }

    /// Every point of a 2° grid further from the region's edge, in Sun
    /// elevation, than the drawing's tolerance (the straight edges between
    /// solved vertices stray from the edge by up to that) is on the side its
    /// Sun elevation says.
    fn assert_drawn_as_seen(sun: &Vector, h: f64, polygons: &[Polygon], context: &str) {
        for i in 0..90 {
            let lat = -89.0 + 2.0 * f64::from(i);
            for j in 0..180 {
                let lon = -179.37 + 2.0 * f64::from(j);
                let elevation = Site::new(Earth::Wgs84, lat, lon, 0.0).look_angles(sun, &Vector::zeros()).elevation_deg;
                if (elevation - h).abs() > DENSIFY_TOLERANCE_DEG {
                    assert_eq!(
                        drawn_inside(polygons, [lon, lat]),
                        elevation < h,
                        "{context}: ({lat}, {lon}) sees the Sun at {elevation}°"
                    );
                }
            }
        }
    }

    #[test]
    fn the_night_at_an_equinox_holds_both_poles_and_is_drawn_valid() {
        // Two times a hostile test found self-intersecting, and the hours around
        // the 2023 equinoxes at 1 min: the subsolar point crosses the equator,
        // both poles are dark while it is within the Sun's parallax (0.0024°)
        // of it, and the day side either crosses ±180° or not.
        let mut both = 0;
        let mut holed = 0;
        for (centre, minutes) in [("2023-03-20T21:24:00Z", 90), ("2023-09-23T06:50:00Z", 90)] {
            let centre = at(centre);
            for minute in -minutes..=minutes {
                let time = centre.checked_add_seconds(60.0 * f64::from(minute)).unwrap();
                let sun = sun_ecef(time);
                let area = night(&sun, 0.0, 256);
                let context = format!("{time}");
                assert_valid(&area.polygons, &context);
                if area.pole == Some(Pole::Both) {
                    both += 1;
                    holed += usize::from(area.polygons.iter().any(|polygon| polygon.len() > 1));
                    assert_eq!(area.polygons.len(), 1, "{context}: the night holding both poles is one polygon");
                }
                if minute % 15 == 0 {
                    assert_drawn_as_seen(&sun, 0.0, &area.polygons, &context);
                }
            }
        }
        // The subsolar latitude moves 0.39° a day near an equinox (23.44° ×
        // 2π / 365.25): both poles are dark while it is within the parallax,
        // 2 × 0.00244° / 0.39° a day = 18 min at each equinox.
        assert!((34..=38).contains(&both), "{both} minutes with both poles dark");
        assert!(holed > 0 && holed < both, "{holed} of {both} with the day side inside the map");
    }

    #[test]
    #[ignore = "a year of regions at 10 min steps: run by .ci/run"]
    fn every_region_of_a_year_at_10_min_is_valid() {
        let start = at("2023-01-01T00:00:00Z");
        let steps = 365 * 24 * 6;
        let checked: usize = (0..steps)
            .into_par_iter()
            .map(|step| {
                let time = start.checked_add_seconds(600.0 * f64::from(step)).unwrap();
                let sun = sun_ecef(time);
                for h in [0.0, -6.0, -12.0, -18.0] {
                    let area = night(&sun, h, 256);
                    assert_valid(&area.polygons, &format!("{time} below {h}°"));
                    if step % 1009 == 0 {
                        assert_drawn_as_seen(&sun, h, &area.polygons, &format!("{time} below {h}°"));
                    }
                }
                4
            })
            .sum();
        assert_eq!(checked, 4 * 52_560);
    }
}
