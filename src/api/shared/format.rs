//! The `format` field: which encoding an answer is written in.
//!
//! Every endpoint that offers more than JSON has its own enum of the formats it
//! offers, made by `offered_formats!`, so that its OpenAPI schema lists exactly
//! those values and a format it does not offer is refused when the body is read
//! (a 422 at `/format` that lists the values it takes). Each converts into
//! [`Format`], which knows the media type and the file extension.

use crate::api::runtime::encoding::Format;

/// Declares an endpoint's format enum: `json` (the default) and the variants
/// listed, each with its name, converting into [`Format`].
///
/// It reads from a string only, so that any other JSON value there is a 422
/// as well (serde_json reads a unit enum from a number as a syntax error).
macro_rules! offered_formats {
    ($(#[$meta:meta])* pub enum $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, utoipa::ToSchema)]
        #[schema(rename_all = "lowercase")]
        pub enum $name {
            /// JSON, the default.
            #[default]
            Json,
            $($(#[$vmeta])* $variant),*
        }

        impl $name {
            const NAMES: &[&str] = &["json", $($text),*];
            const ALL: &[Self] = &[Self::Json, $(Self::$variant),*];
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let name = String::deserialize(deserializer)?;
                Self::NAMES
                    .iter()
                    .position(|&known| known == name)
                    .map(|i| Self::ALL[i])
                    .ok_or_else(|| serde::de::Error::unknown_variant(&name, Self::NAMES))
            }
        }

        impl From<$name> for $crate::api::runtime::encoding::Format {
            fn from(format: $name) -> Self {
                match format {
                    $name::Json => Self::Json,
                    $($name::$variant => Self::$variant),*
                }
            }
        }
    };
}
pub(crate) use offered_formats;

offered_formats! {
    /// The encodings of a ground track or a footprint (JSON is GeoJSON here).
    pub enum GeometryFormat {
        /// KML: placemarks Google Earth draws on the ground.
        Kml = "kml",
        /// CZML: polyline or polygon packets CesiumJS draws on the globe.
        Czml = "czml",
    }
}

/// The format of a drawing (KML or CZML), if `format` is one.
pub fn drawn(format: GeometryFormat) -> Option<Format> {
    matches!(format, GeometryFormat::Kml | GeometryFormat::Czml).then(|| format.into())
}
