//! One way to declare a request: [`request!`], with its source and reusable
//! field groups, each field's doc, bounds and default written once here.
//!
//! ```text
//! request! {
//!     /// A passes request.
//!     #[derive(Debug, Deserialize, ToSchema)]
//!     pub struct PassesRequest {
//!         source: orbit,                                  // orbit, catalog or none
//!         groups: [stations, visibility, magnitude, radio, format(PassesFormat)],
//!         /// The request's own fields follow.
//!         pub start: Option<String>,
//!     }
//! }
//! ```
//!
//! The fields are written out in the struct (rather than `#[serde(flatten)]`)
//! so that deserialisation errors keep their exact JSON pointers, and so that
//! `deny_unknown_fields` works (serde cannot combine it with `flatten`): a
//! misspelt optional field would otherwise be ignored and its default used.
//! The order is the source's fields, the request's own, then the groups'.
//!
//! The sources:
//! * `orbit`: one element set, `tle` or `omm`, with `model`, `strict` and
//!   `opsmode`; the request implements [`HasOrbitSource`](super::source::HasOrbitSource).
//! * `catalog`: any number of them, the same fields; the request implements
//!   [`HasCatalogSource`](super::source::HasCatalogSource).
//! * `none`: no element set (the Sun and the Moon, the night side).
//!
//! The groups:
//! * `stations`: `observer`, or `observers` for several (exactly one).
//! * `orientation`: `earth_orientation`, `iers` or `none`.
//! * `shadow`: `earth_shadow`, `ellipsoid` or `sphere`.
//! * `filters`: `min_max_elevation_deg` and `min_duration_s`, which passes to keep.
//! * `visibility`: `max_sun_elevation_deg` and `visible_only`.
//! * `magnitude`: `standard_magnitude`.
//! * `radio`: `frequency_hz`, and the Doppler it asks for.
//! * `links`: `links`, several radio links instead of `frequency_hz`.
//! * `retune`: `retune_hz`, the step of each pass's retune commands.
//! * `format(T)`: `format`, one of the formats `T` offers
//!   ([`offered_formats!`](super::format::offered_formats)).

/// Declares a request struct: see the [module](self).
macro_rules! request {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            source: $source:ident,
            groups: [$($groups:tt)*],
            $($body:tt)*
        }
    ) => {
        $crate::api::shared::request::request!(@group [$(#[$meta])* pub struct $name] $source [$($body)*] [] [$($groups)*]);
    };

    // The groups, one at a time, their fields appended.
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [, $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [stations $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// The ground station; or `observers` for several (exactly one of the two).
            #[serde(default)]
            pub observer: Option<$crate::api::shared::observer::Observer>,
            /// Several ground stations instead of `observer`, each with a unique
            /// `id` and optionally its own `min_elevation_deg`; at most
            /// max_stations (64 by default). The answer lists the passes over
            /// them all by AOS, each with its `station_id`, as separate
            /// single-station requests would give them.
            #[serde(default, deserialize_with = "crate::api::http::body::stations")]
            #[schema(min_items = 1)]
            pub observers: Option<Vec<$crate::api::shared::stations::Station>>,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [orientation $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// The Earth orientation of the Earth-fixed answers (ECEF,
            /// latitudes and longitudes, look angles, passes, the Sun's place
            /// in the sky): `iers`, ITRF with UT1 − UTC and the polar motion of
            /// the server's IERS series (Vallado et al. 2006), or `none`, UT1 =
            /// UTC and no polar motion (the pseudo-Earth-fixed frame: up to
            /// 0.9 s of rotation and the pole's tenths of an arcsecond off
            /// ITRF). The server's
            /// --earth-orientation (`iers` unless set) when absent; the answer's
            /// `eop` says how the series' values were found.
            #[serde(default)]
            pub earth_orientation: Option<$crate::config::EarthOrientationName>,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [shadow $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// The body whose shadow decides how the satellite is lit
            /// (sunlit_fraction, illumination, eclipses, visibility):
            /// `ellipsoid`, the WGS84 ellipsoid, its limb toward the Sun, or
            /// `sphere`, radius 6378.137 km (eclipses up to seconds longer
            /// near the poles). The server's --earth-shadow (`ellipsoid`
            /// unless set) when absent.
            #[serde(default)]
            pub earth_shadow: Option<$crate::config::EarthShadowName>,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [filters $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// Keep only the passes whose highest elevation reaches this,
            /// degrees in [0, 90] (a station's least culmination, apart from
            /// the threshold that starts and ends a pass).
            #[serde(default)]
            #[schema(minimum = 0.0, maximum = 90.0, example = 30.0)]
            pub min_max_elevation_deg: Option<f64>,
            /// Keep only the passes at least this long (LOS − AOS as answered,
            /// so within the window), seconds, at least 0.
            #[serde(default)]
            #[schema(minimum = 0.0, example = 120.0)]
            pub min_duration_s: Option<f64>,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [visibility $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// The highest observer's Sun elevation at which a pass counts as
            /// visible, degrees in [−90, 90]; −6 is the end of civil twilight.
            #[serde(default = "crate::api::shared::lighting::default_max_sun_elevation")]
            #[schema(default = -6.0, minimum = -90.0, maximum = 90.0)]
            pub max_sun_elevation_deg: f64,
            /// Return only the passes whose visibility type is "visible".
            #[serde(default)]
            #[schema(default = false)]
            pub visible_only: bool,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [magnitude $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// The satellite's standard magnitude (at 1,000 km and 90° phase
            /// angle, as Heavens-Above and McCants' lists give it; a catalog's
            /// every satellite is given it), in [−30, 30]. It needs an
            /// observer; the answer then gives the visual magnitude: every lit
            /// point's, or each visible window's brightest.
            #[serde(default)]
            #[schema(minimum = -30.0, maximum = 30.0, example = -1.8)]
            pub standard_magnitude: Option<f64>,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [radio $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// The link's nominal frequency, Hz, in (0, 1e12]. It needs an
            /// observer (on `/v1/passes`, `track_step_s` too: the Doppler is on
            /// the tracking tables' samples); every sample with look angles gets
            /// doppler_factor = 1 − ṙ/c, doppler_shift_hz = −f·ṙ/c,
            /// received_frequency_hz = f + shift (a downlink transmitted at f)
            /// and uplink_frequency_hz = f / (1 − ṙ/c) (what to transmit for
            /// the satellite to hear f), with ṙ = range_rate_km_s (the
            /// observer's rotating frame, positive receding) and c =
            /// 299792.458 km/s. An approaching satellite (ṙ < 0) is received
            /// higher than it transmits, and is sent to lower.
            #[serde(default)]
            #[schema(exclusive_minimum = 0.0, maximum = 1e12, example = 437.025e6)]
            pub frequency_hz: Option<f64>,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [links $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// Radio links instead of `frequency_hz`: 1 to 16, each a `name`,
            /// the `downlink_hz` the satellite transmits and optionally the
            /// `uplink_hz` it is to hear. With an observer, every sample with
            /// look angles gets `links`: for each, downlink_rx_hz = f_d·(1 −
            /// ṙ/c) (what to receive on) and uplink_tx_hz = f_u / (1 − ṙ/c)
            /// (what to transmit on, so that the satellite hears f_u): both
            /// ends fixed at the satellite, the rule for linear transponders.
            #[serde(default)]
            #[schema(min_items = 1, max_items = 16)]
            pub links: Option<Vec<$crate::api::shared::radio::LinkDto>>,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [retune $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// With `links`: the frequency step of the radio's retune
            /// commands, Hz in [1, 1e9]. Each pass gets `retune`: a command
            /// per link at AOS, then each time the link's downlink_rx_hz or
            /// uplink_tx_hz has moved this far from the value last commanded
            /// (root-found to 1 ns), with both values at that time.
            #[serde(default)]
            #[schema(minimum = 1.0, maximum = 1e9, example = 100.0)]
            pub retune_hz: Option<f64>,
        ] [$($rest)*]);
    };
    (@group $head:tt $source:ident $body:tt [$($fields:tt)*] [format($format:ty) $($rest:tt)*]) => {
        $crate::api::shared::request::request!(@group $head $source $body [$($fields)*
            /// The encoding of the answer: `json` (the default) or another of
            /// the formats this endpoint offers.
            #[serde(default)]
            pub format: $format,
        ] [$($rest)*]);
    };

    // The struct, once the groups are spent.
    (@group [$(#[$meta:meta])* pub struct $name:ident] none [$($body:tt)*] [$($fields:tt)*] []) => {
        $(#[$meta])*
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($body)*
            $($fields)*
        }
    };
    (@group [$(#[$meta:meta])* pub struct $name:ident] orbit [$($body:tt)*] [$($fields:tt)*] []) => {
        $crate::api::shared::request::request!(@group [$(#[$meta])* pub struct $name] none [
            /// A TLE: two lines, or three with a name line first (a `0 ` prefix on the
            /// name is dropped). `\n` or `\r\n` line ends; blank lines around the set and
            /// trailing spaces are ignored. Exactly one of `tle` and `omm` is required.
            #[serde(default)]
            pub tle: Option<String>,
            /// An OMM instead of `tle`: a CelesTrak OMM JSON object (the `FORMAT=json` GP
            /// data), or a string holding one record in CCSDS OMM KVN, CCSDS OMM XML or
            /// CelesTrak's OMM CSV (a JSON array or a text of one record is accepted too;
            /// more than one record is refused: catalogs go to /v1/positions and
            /// /v1/catalog-passes). Its keys are CelesTrak's; keys this service does not
            /// read are accepted (CelesTrak and Space-Track add keys over time) unless one
            /// looks like a misspelling of a key it reads. A key given twice is refused.
            /// MEAN_ELEMENT_THEORY, where given, must be SGP4.
            #[serde(default)]
            #[schema(schema_with = crate::api::http::openapi::omm_schema)]
            pub omm: Option<$crate::api::shared::source::OmmField>,
            /// The propagation model.
            #[serde(default)]
            pub model: $crate::api::shared::source::ModelName,
            /// `true`: column-exact TLE lines with valid checksums. `false`: fields split on
            /// white space and checksums not enforced (the thesis' hand-written sets need it).
            /// Value checks (ranges, NaN, matching catalog numbers) apply either way.
            #[serde(default = "crate::api::shared::source::default_strict")]
            #[schema(default = true)]
            pub strict: bool,
            /// SGP4 operation mode: `"a"` (AFSPC, the default) or `"i"` (improved). They
            /// differ only for deep-space orbits below 0.2 rad inclination whose node
            /// crosses 0; ignored by the kepler model.
            #[serde(default)]
            pub opsmode: $crate::api::shared::source::OpsmodeName,
            $($body)*
        ] [$($fields)*] []);
        $crate::api::shared::request::request!(@impl $name HasOrbitSource source SourceRef);
    };
    (@group [$(#[$meta:meta])* pub struct $name:ident] catalog [$($body:tt)*] [$($fields:tt)*] []) => {
        $crate::api::shared::request::request!(@group [$(#[$meta])* pub struct $name] none [
            /// A catalog: any number of 2LE and 3LE sets, mixed (at most max_catalog_sets,
            /// 20000 by default). Exactly one of `tle` and `omm` is required.
            #[serde(default)]
            pub tle: Option<String>,
            /// A catalog as OMM instead of `tle`: a JSON array of CelesTrak OMM objects
            /// (or one object), or a string in CCSDS OMM KVN (a record at each
            /// CCSDS_OMM_VERS), CCSDS OMM XML (an `<ndm>` of `<omm>`s, or one `<omm>`) or
            /// CelesTrak's OMM CSV, told apart from the text. A document that cannot be
            /// read is refused; a record whose values are wrong is listed in `errors`.
            #[serde(default)]
            #[schema(schema_with = crate::api::http::openapi::omm_catalog_schema)]
            pub omm: Option<$crate::api::shared::source::OmmField>,
            /// The propagation model.
            #[serde(default)]
            pub model: $crate::api::shared::source::ModelName,
            /// Strict column-exact parsing (see the other operations).
            #[serde(default = "crate::api::shared::source::default_strict")]
            #[schema(default = true)]
            pub strict: bool,
            /// SGP4 operation mode.
            #[serde(default)]
            pub opsmode: $crate::api::shared::source::OpsmodeName,
            $($body)*
        ] [$($fields)*] []);
        $crate::api::shared::request::request!(@impl $name HasCatalogSource catalog_source CatalogRef);
    };
    // A source's trait: its fields, borrowed.
    (@impl $name:ident $trait:ident $method:ident $ref:ident) => {
        impl $crate::api::shared::source::$trait for $name {
            fn $method(&self) -> $crate::api::shared::source::$ref<'_> {
                $crate::api::shared::source::$ref {
                    tle: self.tle.as_deref(),
                    omm: self.omm.as_ref(),
                    model: self.model,
                    strict: self.strict,
                    opsmode: self.opsmode,
                }
            }
        }
    };
}
pub(crate) use request;
