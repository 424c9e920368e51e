//! Where on the Earth: a ground station with its horizon and atmosphere, a
//! plain place, a latitude and longitude, and the elevation mask.

use crate::api::http::problem::{ApiError, InputError};
use crate::api::shared::source::EarthName;
use crate::frames::Site;
use crate::passes::{Horizon, HorizonMask, Refraction, Rotator};
use serde::{Deserialize, Serialize};

use utoipa::ToSchema;

/// A latitude and longitude.
#[derive(Debug, Serialize, ToSchema)]
pub struct LatLon {
    /// Latitude, degrees (geodetic on WGS84, geocentric on the sphere).
    pub lat_deg: f64,
    /// Longitude, degrees in [−180, 180).
    pub lon_deg: f64,
}

/// The default elevation mask, degrees: the horizon.
pub(crate) fn default_min_elevation() -> f64 {
    0.0
}

/// An elevation mask in degrees, which must lie in [0, 90].
///
/// # Errors
/// 422 at `pointer`.
pub fn elevation_mask(value: f64, pointer: &str) -> Result<f64, ApiError> {
    if (0.0..=90.0).contains(&value) {
        Ok(value)
    } else {
        Err(ApiError::invalid(InputError::at(pointer, format!("must be in [0, 90] degrees, found {value}"))))
    }
}

/// One point of a horizon mask: `[azimuth_deg, elevation_deg]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaskPoint(pub [f64; 2]);

impl<'de> Deserialize<'de> for MaskPoint {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        crate::api::http::body::numbers(deserializer).map(MaskPoint)
    }
}

/// How a station's elevations are refracted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum RefractionName {
    /// Geometric elevations.
    #[default]
    None,
    /// Sæmundsson's optical refraction (Meeus eq. 16.4), for `pressure_hpa` and `temperature_c`.
    Optical,
    /// ITU-R P.834-9's radio refraction, for the station's height.
    Radio,
}

/// The default air pressure, hPa.
pub(crate) fn default_pressure() -> f64 {
    1010.0
}

/// The default air temperature, °C.
pub(crate) fn default_temperature() -> f64 {
    10.0
}

/// A station's azimuth-elevation rotator: with `track_step_s`, each pass's
/// track then carries its commands (`rotator_azimuth_deg`,
/// `rotator_elevation_deg`, `pointing_error_deg`) and each pass its `rotator`
/// summary (mode, wrap, slew, lag, feasibility).
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"azimuth_range_deg": [0, 450], "max_rate_deg_s": [6, 6], "park": [0, 90]}))]
pub struct RotatorDto {
    /// The azimuth's stops [min, max], degrees: 360 to 540 wide inside
    /// [−540, 540], e.g. [0, 360], [−180, 180], [0, 450].
    #[serde(default = "default_azimuth_range", deserialize_with = "crate::api::http::body::numbers")]
    #[schema(min_items = 2, max_items = 2, example = json!([0, 450]))]
    pub azimuth_range_deg: [f64; 2],
    /// The elevation's stops: [0, 90], or [0, 180] for a flip mount (which
    /// looks at azimuth A, elevation e as A + 180°, 180° − e).
    #[serde(default = "default_elevation_range", deserialize_with = "crate::api::http::body::numbers")]
    #[schema(min_items = 2, max_items = 2, example = json!([0, 90]))]
    pub elevation_range_deg: [f64; 2],
    /// The fastest each axis turns, [azimuth, elevation] degrees per second,
    /// each in (0, 360]: with it, each pass's slew from park and its lag
    /// behind the satellite.
    #[serde(default, deserialize_with = "crate::api::http::body::optional_numbers")]
    #[schema(min_items = 2, max_items = 2, example = json!([6, 6]))]
    pub max_rate_deg_s: Option<[f64; 2]>,
    /// Where the rotator rests before the first pass, [azimuth, elevation]
    /// degrees inside the ranges: the first pass's wrap is the nearest to it.
    #[serde(default, deserialize_with = "crate::api::http::body::optional_numbers")]
    #[schema(min_items = 2, max_items = 2, example = json!([0, 90]))]
    pub park: Option<[f64; 2]>,
    /// The largest lag behind the satellite at which a pass is tracked
    /// (`feasible`), degrees in (0, 180]: about half the antenna's beamwidth.
    #[serde(default = "default_tolerance")]
    #[schema(default = 2.0, exclusive_minimum = 0.0, maximum = 180.0)]
    pub tolerance_deg: f64,
    /// On a flip mount, the passes at least this high are tracked in
    /// `overhead` mode, degrees in [0, 90].
    #[serde(default = "default_overhead_above")]
    #[schema(default = 75.0, minimum = 0.0, maximum = 90.0)]
    pub overhead_above_deg: f64,
}

fn default_azimuth_range() -> [f64; 2] {
    [0.0, 360.0]
}

fn default_elevation_range() -> [f64; 2] {
    [0.0, 90.0]
}

fn default_tolerance() -> f64 {
    Rotator::DEFAULT_TOLERANCE_DEG
}

fn default_overhead_above() -> f64 {
    Rotator::DEFAULT_OVERHEAD_ABOVE_DEG
}

impl RotatorDto {
    /// The rotator of the station at `pointer`, checked.
    ///
    /// # Errors
    /// 422 naming the field under `pointer`.
    pub fn check(&self, pointer: &str) -> Result<Rotator, ApiError> {
        Rotator::new(
            self.azimuth_range_deg,
            self.elevation_range_deg,
            self.max_rate_deg_s,
            self.park,
            self.tolerance_deg,
            self.overhead_above_deg,
        )
        .map_err(|e| ApiError::invalid(InputError::at(format!("{pointer}/rotator/{}", e.field), e.message)))
    }
}

/// Declares a place's, a viewpoint's or a ground station's struct: its own
/// fields, then where it is (for a viewpoint, how the air bends what it sees
/// too, and for a station what it sees above it), each field's doc, bounds
/// and default written once here (written out rather than flattened, as in
/// [`request!`](super::request::request)). `place` declares where alone; a
/// `viewpoint` gets `location()` and `refraction()`, a station `location()`,
/// `rotator()` and `sky()`.
macro_rules! station_struct {
    (@fields [$($extra:tt)*] $(#[$meta:meta])* pub struct $name:ident { $($body:tt)* }) => {
        $(#[$meta])*
        pub struct $name {
            $($body)*
            /// Latitude, degrees in [−90, 90]: geodetic on WGS84, geocentric on the sphere.
            #[schema(minimum = -90.0, maximum = 90.0)]
            pub lat_deg: f64,
            /// Longitude, degrees east in [−180, 360].
            #[schema(minimum = -180.0, maximum = 360.0)]
            pub lon_deg: f64,
            /// Height above the ellipsoid (or sphere), metres in [−1000, 100000].
            #[serde(default)]
            #[schema(minimum = -1000.0, maximum = 100000.0, default = 0.0)]
            pub alt_m: f64,
            $($extra)*
        }

        impl $name {
            /// Where it is.
            pub fn location(&self) -> $crate::api::shared::observer::Location {
                $crate::api::shared::observer::Location { lat_deg: self.lat_deg, lon_deg: self.lon_deg, alt_m: self.alt_m }
            }
        }
    };
    // The air's fields, between a station's mask and its rotator; `$uses`
    // says where the apparent elevation goes.
    (@air $uses:literal [$($before:tt)*] [$($after:tt)*] $(#[$meta:meta])* pub struct $name:ident { $($body:tt)* }) => {
        $crate::api::shared::observer::station_struct!(@fields [
            $($before)*
            /// The atmosphere's bending of the line of sight: with `optical` or
            /// `radio`, `elevation_deg` is the apparent elevation
            #[doc = $uses]
            /// and `geometric_elevation_deg` is
            /// added. Optical: R = (P/1010)(283/(273 + T))(1.02/tan(h + 10.3/(h +
            /// 5.11)) + 0.0019279) arcminutes (Sæmundsson, Meeus eq. 16.4). Radio:
            /// the θ that solves θ − τ(H, θ) = h (ITU-R P.834-9 §1, H the height in
            /// km, clamped to [0, 3]). Below a geometric −1° the bending at −1°.
            #[serde(default)]
            pub refraction: $crate::api::shared::observer::RefractionName,
            /// Air pressure at the observer for optical refraction, hPa in [0, 1200].
            #[serde(default = "crate::api::shared::observer::default_pressure")]
            #[schema(default = 1010.0, minimum = 0.0, maximum = 1200.0)]
            pub pressure_hpa: f64,
            /// Air temperature at the observer for optical refraction, °C in [−90, 60].
            #[serde(default = "crate::api::shared::observer::default_temperature")]
            #[schema(default = 10.0, minimum = -90.0, maximum = 60.0)]
            pub temperature_c: f64,
            $($after)*
        ] $(#[$meta])* pub struct $name { $($body)* });

        impl $name {
            /// What it sees above it (a viewpoint: no mask).
            fn air<'a>(&'a self, horizon: Option<&'a [$crate::api::shared::observer::MaskPoint]>) -> $crate::api::shared::observer::Sky<'a> {
                $crate::api::shared::observer::Sky {
                    horizon,
                    refraction: self.refraction,
                    pressure_hpa: self.pressure_hpa,
                    temperature_c: self.temperature_c,
                    alt_m: self.alt_m,
                }
            }
        }
    };
    (place $(#[$meta:meta])* pub struct $name:ident { $($body:tt)* }) => {
        $crate::api::shared::observer::station_struct!(@fields [] $(#[$meta])* pub struct $name { $($body)* });
    };
    (viewpoint $(#[$meta:meta])* pub struct $name:ident { $($body:tt)* }) => {
        $crate::api::shared::observer::station_struct!(@air
            " in its look angles (an ephemeris' `sun_elevation_deg` stays geometric)"
            [] [] $(#[$meta])* pub struct $name { $($body)* });

        impl $name {
            /// The place's refraction, at `pointer`.
            ///
            /// # Errors
            /// 422 naming the field under `pointer`.
            pub fn refraction(&self, pointer: &str) -> Result<$crate::passes::Refraction, $crate::api::http::problem::ApiError> {
                self.air(None).refraction(pointer)
            }
        }
    };
    ($(#[$meta:meta])* pub struct $name:ident { $($body:tt)* }) => {
        $crate::api::shared::observer::station_struct!(@air
            " everywhere (masks, thresholds, AOS and LOS use it)"
            [
            /// The horizon mask ([`horizon_schema`](crate::api::http::openapi::horizon_schema)
            /// has its description).
            #[serde(default, deserialize_with = "crate::api::http::body::horizon_points")]
            #[schema(schema_with = crate::api::http::openapi::horizon_schema)]
            pub horizon: Option<Vec<$crate::api::shared::observer::MaskPoint>>,
        ] [
            /// The station's rotator: with `track_step_s`, the commands that
            /// follow each pass within its stops.
            #[serde(default)]
            pub rotator: Option<$crate::api::shared::observer::RotatorDto>,
        ] $(#[$meta])* pub struct $name { $($body)* });

        impl $name {
            /// The station's rotator at `pointer`, checked.
            ///
            /// # Errors
            /// 422 naming the field under `pointer`.
            pub fn rotator(&self, pointer: &str) -> Result<Option<$crate::passes::Rotator>, $crate::api::http::problem::ApiError> {
                self.rotator.as_ref().map(|r| r.check(pointer)).transpose()
            }

            /// What the station sees above it.
            pub fn sky(&self) -> $crate::api::shared::observer::Sky<'_> {
                self.air(self.horizon.as_deref())
            }
        }
    };
}
pub(crate) use station_struct;

station_struct! {
    place
    /// A place on the ground (or above it): an attitude's target, an
    /// observation's station.
    #[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
    #[serde(deny_unknown_fields)]
    #[schema(example = json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10.0}))]
    pub struct Location {}
}

station_struct! {
    viewpoint
    /// A place that looks at the sky: where it is, and how the air bends its
    /// lines of sight (an ephemeris' observer, the Sun and Moon's).
    #[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
    #[serde(deny_unknown_fields)]
    #[schema(example = json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10.0}))]
    pub struct Viewpoint {}
}

impl Viewpoint {
    /// The place and its refraction at `pointer`, checked, as a site on
    /// `earth` that sees through `orientation`.
    ///
    /// # Errors
    /// 422 naming the field under `pointer`.
    pub fn site(
        &self,
        pointer: &str,
        earth: crate::frames::Earth,
        orientation: crate::eop::EarthOrientation,
    ) -> Result<(Site, Refraction), ApiError> {
        let location = self.location();
        location.validate(pointer)?;
        Ok((location.site(earth).with_orientation(orientation), self.refraction(pointer)?))
    }
}

impl Location {
    /// The place as a site on `earth`.
    pub fn site(&self, earth: crate::frames::Earth) -> crate::frames::Site {
        crate::frames::Site::new(earth, self.lat_deg, self.lon_deg, self.alt_m)
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// 422 naming the field under `pointer`.
    pub fn validate(&self, pointer: &str) -> Result<(), ApiError> {
        for (name, value, min, max) in [
            ("lat_deg", self.lat_deg, -90.0, 90.0),
            ("lon_deg", self.lon_deg, -180.0, 360.0),
            ("alt_m", self.alt_m, -1_000.0, 100_000.0),
        ] {
            if !(min..=max).contains(&value) {
                return Err(ApiError::invalid(InputError::at(
                    format!("{pointer}/{name}"),
                    format!("{name} must be in [{min}, {max}], found {value}"),
                )));
            }
        }
        Ok(())
    }
}

/// A station's horizon and atmosphere, as asked for.
#[derive(Debug, Clone, Copy)]
pub struct Sky<'a> {
    /// The mask's points.
    pub horizon: Option<&'a [MaskPoint]>,
    /// The refraction model.
    pub refraction: RefractionName,
    /// Air pressure, hPa.
    pub pressure_hpa: f64,
    /// Air temperature, °C.
    pub temperature_c: f64,
    /// The station's height, m.
    pub alt_m: f64,
}

impl Sky<'_> {
    /// The horizon of a station at `pointer` whose least elevation is
    /// `min_elevation_deg` (checked already).
    ///
    /// # Errors
    /// 422 naming the field under `pointer`.
    pub fn horizon(&self, pointer: &str, min_elevation_deg: f64) -> Result<Horizon, ApiError> {
        let mask = match self.horizon {
            Some(points) => {
                let points: Vec<(f64, f64)> = points.iter().map(|p| (p.0[0], p.0[1])).collect();
                let mask = HorizonMask::new(&points).map_err(|error| {
                    let at = error
                        .index()
                        .map_or_else(|| format!("{pointer}/horizon"), |i| format!("{pointer}/horizon/{i}"));
                    ApiError::invalid(InputError::at(at, format!("{error}")))
                })?;
                Some(mask)
            }
            None => None,
        };
        Ok(Horizon { min_elevation_deg, mask, refraction: self.refraction(pointer)? })
    }

    /// The refraction of a station at `pointer`.
    ///
    /// # Errors
    /// 422 naming the field under `pointer`.
    pub fn refraction(&self, pointer: &str) -> Result<Refraction, ApiError> {
        for (name, value, min, max) in
            [("pressure_hpa", self.pressure_hpa, 0.0, 1_200.0), ("temperature_c", self.temperature_c, -90.0, 60.0)]
        {
            if !(min..=max).contains(&value) {
                return Err(ApiError::invalid(InputError::at(
                    format!("{pointer}/{name}"),
                    format!("{name} must be in [{min}, {max}], found {value}"),
                )));
            }
        }
        Ok(match self.refraction {
            RefractionName::None => Refraction::None,
            RefractionName::Optical => {
                Refraction::Optical { pressure_hpa: self.pressure_hpa, temperature_c: self.temperature_c }
            }
            RefractionName::Radio => Refraction::Radio { height_km: self.alt_m / 1_000.0 },
        })
    }
}

station_struct! {
    /// A ground station: where it is, and what it sees above it.
    #[derive(Debug, Clone, Deserialize, ToSchema)]
    #[serde(deny_unknown_fields)]
    #[schema(example = json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10.0}))]
    pub struct Observer {}
}

impl Observer {
    /// The observer of a pass search (`/observer`) as a site on `earth` that
    /// sees satellites through `orientation`, with its horizon
    /// (`/min_elevation_deg` and the mask) checked too.
    ///
    /// # Errors
    /// 422 naming the field.
    pub fn station(
        &self,
        earth: EarthName,
        orientation: crate::eop::EarthOrientation,
        min_elevation_deg: f64,
    ) -> Result<(Site, Horizon), ApiError> {
        self.validate("/observer")?;
        elevation_mask(min_elevation_deg, "/min_elevation_deg")?;
        Ok((self.site(earth.into()).with_orientation(orientation), self.sky().horizon("/observer", min_elevation_deg)?))
    }

    /// The observer as a site on `earth`.
    pub fn site(&self, earth: crate::frames::Earth) -> Site {
        self.location().site(earth)
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// 422 naming the field under `pointer`.
    pub fn validate(&self, pointer: &str) -> Result<(), ApiError> {
        self.location().validate(pointer)?;
        self.sky().refraction(pointer).map(drop)
    }
}
