//! Where on the Earth: a ground observer, a latitude and longitude, and the
//! elevation mask.

use crate::api::http::problem::{ApiError, InputError};
use crate::api::shared::source::EarthName;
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

/// An observer on the ground (or above it).
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10.0}))]
pub struct Observer {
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
}

impl Observer {
    /// The observer of a pass search (`/observer`) as a site on `earth`, with its
    /// elevation mask (`/min_elevation_deg`) checked too.
    ///
    /// # Errors
    /// 422 naming the field.
    pub fn station(&self, earth: EarthName, min_elevation_deg: f64) -> Result<crate::frames::Site, ApiError> {
        self.validate("/observer")?;
        elevation_mask(min_elevation_deg, "/min_elevation_deg")?;
        Ok(self.site(earth.into()))
    }

    /// The observer as a site on `earth`.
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
