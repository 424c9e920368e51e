//! The instantaneous access area (the thesis' View_IAA): the ground points that
//! see the satellite at or above an elevation mask.
//!
//! On the sphere the boundary is the thesis' circle of Earth central angle
//! λ = acos(R cos ε / r) − ε around the sub-satellite point (λ = acos(R/r) at
//! ε = 0). On WGS84 each boundary vertex is solved on the ellipsoid: along the
//! great circle leaving the geodetic sub-satellite point at azimuth α, the ground
//! point (height 0) whose geodetic vertical sees the satellite at exactly ε, by
//! bisection to 1e-12 rad. Vertices are then added between neighbours wherever
//! the straight lon/lat segment strays from the mask by more than
//! [`DENSIFY_TOLERANCE_DEG`], and wherever an edge turns more than
//! [`MAX_EDGE_TURN_DEG`] in longitude (near a pole, so that the ring winds
//! round the poles it contains and no others). The ring is then closed along a
//! pole it contains or cut at ±180°, counter-clockwise (RFC 7946); an area that
//! holds both poles (more than a hemisphere: the night side at an equinox) is
//! the whole map less the area the ring encloses.

use geographiclib_rs::{Geodesic, InverseGeodesic};

use super::LonLat;
use crate::constants::{EARTH_RADIUS_KM, WGS84_A_KM, WGS84_B_KM};
use crate::frames::{Earth, Geodetic, Vector};

/// The largest elevation error allowed at the middle of a drawn edge, degrees.
pub const DENSIFY_TOLERANCE_DEG: f64 = 0.2;
/// Deepest halving of an edge while densifying.
const MAX_DENSIFY_DEPTH: u32 = 12;
/// Most boundary vertices densification may produce, bounding the work.
pub const MAX_VERTICES: usize = 20_000;
/// The largest change of longitude along a drawn edge, degrees: an edge that
/// turns more is halved, however well it holds the mask, so that which side of
/// a pole the boundary passes is solved rather than guessed.
pub const MAX_EDGE_TURN_DEG: f64 = 30.0;
/// Deepest halving of an edge that turns too far in longitude: the azimuths
/// are then a few ulps apart, and the boundary passes within about 1e-12° of
/// the pole.
const MAX_TURN_DEPTH: u32 = 48;

/// A polygon as GeoJSON writes it: its exterior ring (closed, counter-
/// clockwise), then its holes (closed, clockwise).
pub type Polygon = Vec<Vec<LonLat>>;

/// The poles an area contains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pole {
    /// The North pole.
    North,
    /// The South pole.
    South,
    /// Both: the area is more than a hemisphere.
    Both,
}

impl Pole {
    /// The pole's name, lower case, as the answers write it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::North => "north",
            Self::South => "south",
            Self::Both => "both",
        }
    }
}

/// An access area.
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    /// The sub-satellite point, with the satellite's height.
    pub subpoint: Geodetic,
    /// The elevation mask, degrees.
    pub min_elevation_deg: f64,
    /// Solved boundary vertices in azimuth order (densified, not cut): every one
    /// sees the satellite at the mask. Empty when no ground point does.
    pub boundary: Vec<LonLat>,
    /// The area as drawn, within [−180, 180] × [−90, 90]: one polygon, or two
    /// when cut at ±180°; an exterior ring each, and a hole only in an area
    /// that holds both poles and whose complement does not cross ±180°. Empty
    /// when nothing sees it.
    pub polygons: Vec<Polygon>,
    /// The poles inside the area, if any.
    pub pole: Option<Pole>,
    /// Largest angle at the Earth's centre between the sub-satellite point and a
    /// boundary vertex, degrees (on the sphere exactly λ).
    pub earth_central_angle_deg: f64,
    /// Largest geodesic distance from the sub-satellite point to a boundary
    /// vertex, km (on WGS84 by Karney's method; on the sphere R·λ).
    pub ground_radius_km: f64,
}

/// The ground point in direction `u` (unit vector, ECEF) on the model surface.
fn surface_point(earth: Earth, u: &Vector) -> Vector {
    match earth {
        Earth::Sphere => u * EARTH_RADIUS_KM,
        Earth::Wgs84 => {
            let a2 = WGS84_A_KM * WGS84_A_KM;
            let b2 = WGS84_B_KM * WGS84_B_KM;
            u / ((u.x * u.x + u.y * u.y) / a2 + u.z * u.z / b2).sqrt()
        }
    }
}

/// Unit normal of the model surface at surface point `g`.
fn surface_normal(earth: Earth, g: &Vector) -> Vector {
    match earth {
        Earth::Sphere => g.normalize(),
        Earth::Wgs84 => {
            let a2 = WGS84_A_KM * WGS84_A_KM;
            let b2 = WGS84_B_KM * WGS84_B_KM;
            Vector::new(g.x / a2, g.y / a2, g.z / b2).normalize()
        }
    }
}

/// Elevation in degrees of the satellite at `r` seen from surface point `g`.
fn elevation_from(earth: Earth, g: &Vector, r: &Vector) -> f64 {
    let rho = r - g;
    (surface_normal(earth, g).dot(&rho) / rho.norm()).clamp(-1.0, 1.0).asin().to_degrees()
}

fn lon_lat(earth: Earth, g: &Vector) -> LonLat {
    let p = earth.subpoint(g);
    [p.lon_deg, p.lat_deg]
}

/// The great circles leaving the sub-satellite point.
struct Fan {
    earth: Earth,
    r: Vector,
    centre: Vector,
    north: Vector,
    east: Vector,
    mask_deg: f64,
}

impl Fan {
    fn new(earth: Earth, r: &Vector, mask_deg: f64) -> (Self, Geodetic) {
        let subpoint = earth.subpoint(r);
        // The centre is the surface point under the satellite along the model's
        // vertical, where the elevation is exactly 90°.
        let centre_point = earth.to_ecef(subpoint.lat_deg, subpoint.lon_deg, 0.0);
        let centre = centre_point.normalize();
        let east = Vector::new(-centre.y, centre.x, 0.0);
        let east = if east.norm() < 1e-12 { Vector::new(0.0, 1.0, 0.0) } else { east.normalize() };
        let north = centre.cross(&east);
        (Self { earth, r: *r, centre, north, east, mask_deg }, subpoint)
    }

    /// The unit direction at central angle `psi` along azimuth `alpha` (rad).
    fn direction(&self, alpha: f64, psi: f64) -> Vector {
        let (sin_a, cos_a) = alpha.sin_cos();
        let (sin_p, cos_p) = psi.sin_cos();
        self.centre * cos_p + (self.north * cos_a + self.east * sin_a) * sin_p
    }

    fn elevation(&self, alpha: f64, psi: f64) -> f64 {
        let g = surface_point(self.earth, &self.direction(alpha, psi));
        elevation_from(self.earth, &g, &self.r)
    }

    /// Central angle of the boundary along `alpha`.
    fn boundary_angle(&self, alpha: f64) -> f64 {
        let radius = self.r.norm();
        match self.earth {
            Earth::Sphere => {
                let mask = self.mask_deg.to_radians();
                (EARTH_RADIUS_KM * mask.cos() / radius).clamp(-1.0, 1.0).acos() - mask
            }
            Earth::Wgs84 => {
                // Below the horizon of a sphere of the polar radius no ground point
                // of the ellipsoid can see the satellite.
                let mut high = (WGS84_B_KM / radius).clamp(-1.0, 1.0).acos() + 0.05;
                while self.elevation(alpha, high) >= self.mask_deg && high < std::f64::consts::FRAC_PI_2 {
                    high = (high + 0.1).min(std::f64::consts::FRAC_PI_2);
                }
                let mut low = 0.0;
                while high - low > 1e-12 {
                    let middle = 0.5 * (low + high);
                    if self.elevation(alpha, middle) >= self.mask_deg {
                        low = middle;
                    } else {
                        high = middle;
                    }
                }
                0.5 * (low + high)
            }
        }
    }

    /// The boundary vertex along `alpha`: (lon/lat, central angle).
    fn vertex(&self, alpha: f64) -> (LonLat, f64) {
        let psi = self.boundary_angle(alpha);
        (lon_lat(self.earth, &surface_point(self.earth, &self.direction(alpha, psi))), psi)
    }

    /// Elevation seen from a lon/lat point on the surface.
    fn elevation_at(&self, point: LonLat) -> f64 {
        let g = self.earth.to_ecef(point[1], point[0], 0.0);
        elevation_from(self.earth, &g, &self.r)
    }
}

/// `b`'s longitude moved by whole turns to within 180° of `a`'s.
fn unwrap_near(a: f64, b: f64) -> f64 {
    b - 360.0 * ((b - a) / 360.0).round()
}

/// The access area of a satellite at ECEF position `r_ecef` for an elevation mask,
/// from `points` azimuths (at least 3) before densification.
///
/// # Example
/// ```
/// use satrack::{frames::{Earth, Vector}, geo::footprint::footprint};
/// // A geostationary satellite over (0°, 0°): the horizon circle has λ ≈ 81.3°.
/// let area = footprint(&Vector::new(42_164.0, 0.0, 0.0), Earth::Sphere, 0.0, 256);
/// assert!((area.earth_central_angle_deg - (6378.137f64 / 42_164.0).acos().to_degrees()).abs() < 1e-9);
/// assert_eq!(area.polygons.len(), 1);
/// ```
pub fn footprint(r_ecef: &Vector, earth: Earth, min_elevation_deg: f64, points: usize) -> Footprint {
    let (fan, subpoint) = Fan::new(earth, r_ecef, min_elevation_deg);
    let mut result = Footprint {
        subpoint,
        min_elevation_deg,
        boundary: Vec::new(),
        polygons: Vec::new(),
        pole: None,
        earth_central_angle_deg: 0.0,
        ground_radius_km: 0.0,
    };
    // The centre sees the satellite at 90°: nothing does at a higher mask, and a
    // satellite inside the Earth is seen by nothing above it.
    if min_elevation_deg >= 90.0 || r_ecef.norm() <= surface_point(earth, &fan.centre).norm() {
        return result;
    }
    let n = points.max(3);
    let alphas: Vec<f64> = (0..n).map(|k| std::f64::consts::TAU * k as f64 / n as f64).collect();
    let vertices: Vec<(f64, LonLat, f64)> = alphas
        .iter()
        .map(|&alpha| {
            let (point, psi) = fan.vertex(alpha);
            (alpha, point, psi)
        })
        .collect();

    let mut boundary = Vec::with_capacity(2 * n);
    let mut max_psi = 0.0f64;
    for i in 0..n {
        let (alpha0, p0, psi0) = vertices[i];
        let (alpha1, p1, _) =
            if i + 1 < n { vertices[i + 1] } else { (std::f64::consts::TAU, vertices[0].1, vertices[0].2) };
        boundary.push(p0);
        max_psi = max_psi.max(psi0);
        densify(&fan, alpha0, p0, alpha1, p1, 0, &mut boundary, &mut max_psi);
    }

    result.earth_central_angle_deg = max_psi.to_degrees();
    result.ground_radius_km = match earth {
        Earth::Sphere => EARTH_RADIUS_KM * max_psi,
        Earth::Wgs84 => {
            let geodesic = Geodesic::wgs84();
            boundary
                .iter()
                .map(|p| InverseGeodesic::<f64>::inverse(&geodesic, subpoint.lat_deg, subpoint.lon_deg, p[1], p[0]))
                .fold(0.0, f64::max)
                // Geodesic::wgs84() works in metres.
                / 1_000.0
        }
    };
    let holds = |lat: f64| fan.elevation_at([0.0, lat]) >= min_elevation_deg;
    result.pole = match (holds(90.0), holds(-90.0)) {
        (true, true) => Some(Pole::Both),
        (true, false) => Some(Pole::North),
        (false, true) => Some(Pole::South),
        (false, false) => None,
    };
    result.polygons = match result.pole {
        None => cut_ring(&boundary).into_iter().map(|ring| vec![ring]).collect(),
        Some(Pole::North) => vec![vec![pole_ring(&boundary, 90.0)]],
        Some(Pole::South) => vec![vec![pole_ring(&boundary, -90.0)]],
        Some(Pole::Both) => vec![map_less(&cut_ring(&boundary))],
    };
    result.boundary = boundary;
    result
}

/// Adds vertices between `p0` (azimuth `alpha0`) and `p1` while the drawn
/// midpoint's elevation is off the mask by more than the tolerance, or the
/// edge turns more than [`MAX_EDGE_TURN_DEG`] in longitude.
#[allow(clippy::too_many_arguments)]
fn densify(
    fan: &Fan,
    alpha0: f64,
    p0: LonLat,
    alpha1: f64,
    p1: LonLat,
    depth: u32,
    out: &mut Vec<LonLat>,
    max_psi: &mut f64,
) {
    if depth >= MAX_TURN_DEPTH || out.len() >= MAX_VERTICES {
        return;
    }
    let lon1 = unwrap_near(p0[0], p1[0]);
    let turns = (lon1 - p0[0]).abs() > MAX_EDGE_TURN_DEG;
    if !turns {
        if depth >= MAX_DENSIFY_DEPTH {
            return;
        }
        let drawn = [crate::frames::normalize_longitude_deg(0.5 * (p0[0] + lon1)), 0.5 * (p0[1] + p1[1])];
        if (fan.elevation_at(drawn) - fan.mask_deg).abs() <= DENSIFY_TOLERANCE_DEG {
            return;
        }
    }
    let alpha = 0.5 * (alpha0 + alpha1);
    if alpha <= alpha0 || alpha >= alpha1 {
        return;
    }
    let (middle, psi) = fan.vertex(alpha);
    *max_psi = max_psi.max(psi);
    densify(fan, alpha0, p0, alpha, middle, depth + 1, out, max_psi);
    out.push(middle);
    densify(fan, alpha, middle, alpha1, p1, depth + 1, out, max_psi);
}

/// Twice the signed area of a closed ring in the lon/lat plane (positive: counter-clockwise).
pub fn signed_area(ring: &[LonLat]) -> f64 {
    ring.windows(2).map(|w| w[0][0] * w[1][1] - w[1][0] * w[0][1]).sum()
}

fn close_and_orient(mut ring: Vec<LonLat>) -> Vec<LonLat> {
    ring.dedup();
    if let Some(&first) = ring.first()
        && ring.last() != Some(&first)
    {
        ring.push(first);
    }
    if signed_area(&ring) < 0.0 {
        ring.reverse();
    }
    ring
}

/// The ring of an area containing a pole: the boundary from −180° to +180° in
/// longitude, then along the pole's latitude back to the start.
fn pole_ring(boundary: &[LonLat], pole_lat: f64) -> Vec<LonLat> {
    // Unwrap the loop and make it run eastward.
    let mut lons = Vec::with_capacity(boundary.len() + 1);
    let mut previous = boundary[0][0];
    for p in boundary.iter().chain(std::iter::once(&boundary[0])) {
        previous = unwrap_near(previous, p[0]);
        lons.push(previous);
    }
    let mut points: Vec<LonLat> =
        lons.iter().zip(boundary.iter().chain(std::iter::once(&boundary[0]))).map(|(&lon, p)| [lon, p[1]]).collect();
    if points.last().unwrap()[0] < points[0][0] {
        points.reverse();
    }
    // Find the edge that crosses the antimeridian (180 + 360k) and start after it.
    let turn = |lon: f64| ((lon - 180.0) / 360.0).floor();
    let crossing = (0..points.len() - 1).find(|&i| turn(points[i][0]) != turn(points[i + 1][0])).unwrap_or(0);
    let (a, b) = (points[crossing], points[crossing + 1]);
    let edge = 180.0 + 360.0 * turn(b[0]);
    let t = if b[0] == a[0] { 0.0 } else { (edge - a[0]) / (b[0] - a[0]) };
    let lat = a[1] + t * (b[1] - a[1]);
    let mut ring = vec![[-180.0, lat]];
    let open = &points[..points.len() - 1];
    for k in 1..=open.len() {
        let p = open[(crossing + k) % open.len()];
        ring.push([crate::frames::normalize_longitude_deg(p[0]), p[1]]);
    }
    // The last pushed point precedes the crossing; fix longitudes that normalised
    // to −180 at the very end of the eastward run.
    let len = ring.len();
    if let Some(last) = ring.last_mut()
        && last[0] == -180.0
        && len > 2
    {
        last[0] = 180.0;
    }
    ring.push([180.0, lat]);
    ring.push([180.0, pole_lat]);
    ring.push([-180.0, pole_lat]);
    close_and_orient(ring)
}

/// The whole map less `pieces` (pole-free closed counter-clockwise rings
/// within [−180, 180], as [`cut_ring`] makes them): the polygon of an area
/// that holds both poles. A piece off the map's edges is a hole; a piece on
/// its east or west edge (an area cut at ±180°) is a bite out of the exterior
/// ring, which follows the piece's boundary from where it meets the edge to
/// where it leaves it.
fn map_less(pieces: &[Vec<LonLat>]) -> Polygon {
    let mut holes = Vec::new();
    // (latitude where the exterior ring meets the piece, the bite's vertices).
    let mut east: Vec<(f64, Vec<LonLat>)> = Vec::new();
    let mut west: Vec<(f64, Vec<LonLat>)> = Vec::new();
    for piece in pieces {
        let open = &piece[..piece.len() - 1];
        let Some((start, end)) = edge_run(open) else {
            let mut hole = piece.clone();
            hole.reverse();
            holes.push(hole);
            continue;
        };
        // The exterior ring, counter-clockwise, meets open[start] first and
        // then goes round the piece the other way to open[end].
        let n = open.len();
        let mut bite = Vec::with_capacity(n + 1);
        let mut i = start;
        loop {
            bite.push(open[i]);
            if i == end {
                break;
            }
            i = (i + n - 1) % n;
        }
        let first = bite[0];
        if first[0] > 0.0 { east.push((first[1], bite)) } else { west.push((first[1], bite)) }
    }
    // Up the east edge, then down the west one.
    east.sort_by(|a, b| a.0.total_cmp(&b.0));
    west.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut ring = vec![[-180.0, -90.0], [180.0, -90.0]];
    ring.extend(east.into_iter().flat_map(|(_, bite)| bite));
    ring.extend([[180.0, 90.0], [-180.0, 90.0]]);
    ring.extend(west.into_iter().flat_map(|(_, bite)| bite));
    let mut polygon = vec![close_and_orient(ring)];
    polygon.extend(holes);
    polygon
}

/// Where an open counter-clockwise ring runs along the map's east or west
/// edge: from `open[start]` to `open[end]`, two vertices or more (its curve
/// then goes from `open[end]` back to `open[start]`). None when it does not
/// (it touches the edge at one vertex at most).
fn edge_run(open: &[LonLat]) -> Option<(usize, usize)> {
    let n = open.len();
    let on_edge = |i: usize| open[i % n][0].abs() == 180.0;
    let end = (0..n).find(|&i| on_edge(i) && !on_edge(i + 1))?;
    let start = (0..n).map(|k| (end + n - k) % n).find(|&i| !on_edge(i + n - 1))?;
    (start != end).then_some((start, end))
}

/// Clips a polygon (unwrapped longitudes) to `lo ≤ lon ≤ hi` (Sutherland–Hodgman
/// against two vertical lines: the clip region is convex).
fn clip(ring: &[LonLat], lo: f64, hi: f64) -> Vec<LonLat> {
    let against = |input: Vec<LonLat>, edge: f64, keep_below: bool| -> Vec<LonLat> {
        let inside = |p: &LonLat| if keep_below { p[0] <= edge } else { p[0] >= edge };
        let mut out = Vec::with_capacity(input.len() + 4);
        for i in 0..input.len() {
            let current = input[i];
            let previous = input[(i + input.len() - 1) % input.len()];
            let crossing = || {
                let t = (edge - previous[0]) / (current[0] - previous[0]);
                [edge, previous[1] + t * (current[1] - previous[1])]
            };
            match (inside(&previous), inside(&current)) {
                (true, true) => out.push(current),
                (true, false) => out.push(crossing()),
                (false, true) => {
                    out.push(crossing());
                    out.push(current);
                }
                (false, false) => {}
            }
        }
        out
    };
    let open = ring.to_vec();
    against(against(open, hi, true), lo, false)
}

/// The ring of an area without a pole: one polygon, or two when it crosses ±180°.
fn cut_ring(boundary: &[LonLat]) -> Vec<Vec<LonLat>> {
    let mut previous = boundary[0][0];
    let unwrapped: Vec<LonLat> = boundary
        .iter()
        .map(|p| {
            previous = unwrap_near(previous, p[0]);
            [previous, p[1]]
        })
        .collect();
    let (min, max) =
        unwrapped.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[0]), hi.max(p[0])));
    let mut polygons = Vec::new();
    for shift in [0.0, -360.0, 360.0] {
        if (shift < 0.0 && max <= 180.0) || (shift > 0.0 && min >= -180.0) {
            continue;
        }
        let shifted: Vec<LonLat> = unwrapped.iter().map(|p| [p[0] + shift, p[1]]).collect();
        let clipped = clip(&shifted, -180.0, 180.0);
        if clipped.len() >= 3 {
            polygons.push(close_and_orient(clipped));
        }
    }
    polygons
}
