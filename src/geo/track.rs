//! Sub-satellite tracks and their cutting at ±180° (RFC 7946 §3.1.9).

use super::LonLat;
use crate::frames::{Earth, EarthOrientation, EarthRotation};
use crate::propagate::{PropagationError, Propagator};
use crate::time::Instant;

/// One sub-satellite point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSample {
    /// The sample's time.
    pub time: Instant,
    /// Latitude, degrees (geodetic on WGS84, geocentric on the sphere).
    pub lat_deg: f64,
    /// Longitude, degrees in [−180, 180).
    pub lon_deg: f64,
    /// Height of the satellite above the Earth model, km.
    pub alt_km: f64,
}

/// The sub-satellite points at `times` (the thesis' View_SSP: longitude = right
/// ascension − GMST, latitude from the Earth model), in the Earth-fixed frame
/// of `orientation`.
///
/// # Errors
/// The first [`PropagationError`] met.
pub fn ground_track(
    propagator: &Propagator,
    times: &[Instant],
    earth: Earth,
    orientation: EarthOrientation,
) -> Result<Vec<TrackSample>, PropagationError> {
    let states = propagator.states(times)?;
    Ok(times
        .iter()
        .zip(states)
        .map(|(&time, state)| {
            let point = earth.subpoint_of_teme(&state.position_km, &EarthRotation::at(time, orientation));
            TrackSample { time, lat_deg: point.lat_deg, lon_deg: point.lon_deg, alt_km: point.alt_km }
        })
        .collect())
}

/// Splits a path into runs of neighbouring points in the same state, in
/// order. A run ends on the first point of the next state, which is so on
/// both runs: the segment across a change belongs to the earlier state and
/// the drawn line has no gap. The last run may be a lone point.
///
/// # Example
/// ```
/// let path = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]];
/// let runs = satrack::geo::track::runs_by_state(&path, &['a', 'a', 'b', 'b']);
/// assert_eq!(runs, [('a', vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), ('b', vec![[2.0, 0.0], [3.0, 0.0]])]);
/// ```
pub fn runs_by_state<S: Copy + PartialEq>(path: &[LonLat], states: &[S]) -> Vec<(S, Vec<LonLat>)> {
    let mut runs: Vec<(S, Vec<LonLat>)> = Vec::new();
    for (&point, &state) in path.iter().zip(states) {
        match runs.last_mut() {
            Some((current, run)) if *current == state => run.push(point),
            Some((_, run)) => {
                run.push(point);
                runs.push((state, vec![point]));
            }
            None => runs.push((state, vec![point])),
        }
    }
    runs
}

/// Latitude where the great circle through two points crosses the antimeridian.
///
/// The points are taken on the unit sphere; the crossing is where their great
/// circle meets the half-plane y = 0, x < 0.
fn antimeridian_latitude(a: LonLat, b: LonLat) -> f64 {
    let unit = |p: LonLat| {
        let (sin_lat, cos_lat) = p[1].to_radians().sin_cos();
        let (sin_lon, cos_lon) = p[0].to_radians().sin_cos();
        [cos_lat * cos_lon, cos_lat * sin_lon, sin_lat]
    };
    let (u, v) = (unit(a), unit(b));
    let t = u[1] / (u[1] - v[1]);
    let p = [u[0] + t * (v[0] - u[0]), u[2] + t * (v[2] - u[2])];
    p[1].atan2(p[0].abs()).to_degrees()
}

/// Cuts a path of longitude/latitude points wherever it crosses ±180°, putting
/// the crossing point on both sides (at +180 and −180, same latitude), so that
/// map libraries draw it with no line across the map.
///
/// A step of more than 180° in longitude between neighbours is taken as a
/// crossing (the shorter way round).
///
/// Every part has at least two positions, as an RFC 7946 LineString must
/// (§3.1.4): a part of one, which a lone sample makes, or a sample on −180° at
/// an end of the path (the crossing point then being the sample itself), is left
/// out, so a path of fewer than two points gives no parts.
///
/// # Example
/// ```
/// let parts = satrack::geo::track::split_at_antimeridian(&[[170.0, 0.0], [-170.0, 10.0]]);
/// assert_eq!(parts.len(), 2);
/// assert_eq!(parts[0].last().unwrap()[0], 180.0);
/// assert_eq!(parts[1][0][0], -180.0);
/// assert_eq!(parts[0].last().unwrap()[1], parts[1][0][1]);
/// ```
pub fn split_at_antimeridian(points: &[LonLat]) -> Vec<Vec<LonLat>> {
    let mut parts: Vec<Vec<LonLat>> = Vec::new();
    let mut current: Vec<LonLat> = Vec::new();
    for &point in points {
        if let Some(&previous) = current.last() {
            let step = point[0] - previous[0];
            if step.abs() > 180.0 {
                let lat = antimeridian_latitude(previous, point);
                // Eastward over +180 when the step is negative (e.g. 170 → −170).
                let (leave, enter) = if step < 0.0 { (180.0, -180.0) } else { (-180.0, 180.0) };
                if previous[0] != leave {
                    current.push([leave, lat]);
                }
                parts.push(std::mem::take(&mut current));
                if point[0] != enter {
                    current.push([enter, lat]);
                }
            }
        }
        current.push(point);
    }
    if !current.is_empty() {
        parts.push(current);
    }
    parts.retain(|part| part.len() >= 2);
    parts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn westward_crossings_cut_the_other_way() {
        let parts = split_at_antimeridian(&[[-175.0, -5.0], [175.0, 5.0], [165.0, 10.0]]);
        assert_eq!(parts.len(), 2);
        assert_eq!(*parts[0].last().unwrap(), [-180.0, parts[1][0][1]]);
        assert_eq!(parts[1][0][0], 180.0);
        assert!(parts[1][0][1].abs() < 1e-9, "the crossing of a symmetric step is on the equator");
    }

    #[test]
    fn no_part_has_fewer_than_two_positions() {
        assert!(split_at_antimeridian(&[]).is_empty());
        assert!(split_at_antimeridian(&[[10.0, 20.0]]).is_empty(), "one sample is no line");
        // A last sample on −180 after an eastward crossing: the part after the cut
        // would be that sample alone.
        let parts = split_at_antimeridian(&[[170.0, 0.0], [179.0, 1.0], [-180.0, 2.0]]);
        assert_eq!(parts.len(), 1, "{parts:?}");
        assert_eq!(parts[0].len(), 3);
        assert_eq!(parts[0].last().unwrap()[0], 180.0);
        // A first sample on −180 followed by a westward crossing: the part before it.
        let parts = split_at_antimeridian(&[[-180.0, 2.0], [179.0, 1.0], [170.0, 0.0]]);
        assert_eq!(parts.len(), 1, "{parts:?}");
        assert_eq!(parts[0][0][0], 180.0);
        assert!(parts.iter().all(|part| part.len() >= 2));
    }

    #[test]
    fn a_point_on_minus_180_is_not_duplicated() {
        let parts = split_at_antimeridian(&[[179.0, 0.0], [-180.0, 1.0], [-179.0, 2.0]]);
        assert_eq!(parts.len(), 2);
        assert_eq!(parts[1][0], [-180.0, 1.0]);
        let crossing = *parts[0].last().unwrap();
        assert_eq!(crossing[0], 180.0);
        assert!((crossing[1] - 1.0).abs() < 1e-12);
    }
}
