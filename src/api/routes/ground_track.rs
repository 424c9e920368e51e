//! `POST /v1/ground-track`: the sub-satellite points over time, the thesis'
//! View_SSP.

use axum::extract::State;
use axum::response::Response;
use geojson::{Feature, Geometry, GeometryValue, JsonObject};
use serde::Deserialize;
use serde_json::json;
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::geojson::{FeatureCollectionType, FeatureType, MultiLineString, Point};
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::runtime::encoding::Format;
use crate::api::shared::format::{GeometryFormat, drawn};
use crate::api::shared::header::{SatelliteHeader, Span};
use crate::api::shared::lighting::IlluminationName;
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::request::request;
use crate::api::shared::source::{EarthName, HasOrbitSource, ISS_2023, ModelName};
use crate::api::shared::time::{optional_time, stop_after};
use crate::formats::geojson::LazyFeatureCollection;
use crate::formats::geojson::properties;
use crate::formats::{Satellite, TrackLine, czml, kml};
use crate::geo::LonLat;
use crate::geo::track::{TrackSample, ground_track, runs_by_state, split_at_antimeridian};
use crate::light::shadow::Illumination;
use crate::light::shadow::lit_ground_track;
use crate::light::sky::SunTrack;
use crate::time::{Instant, time_grid};
use crate::work::Work;

fn default_track_step() -> f64 {
    120.0
}
request! {
    /// A ground-track request.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({"tle": ISS_2023, "start": "2023-07-05T00:00:00Z", "duration_s": 5400, "step_s": 60}))]
    pub struct GroundTrackRequest {
        source: orbit,
        groups: [orientation, shadow, format(GeometryFormat)],
        /// First sample (RFC 3339); the element set's epoch when absent.
        #[serde(default)]
        pub start: Option<String>,
        /// Span of the track, seconds (the last sample is at start + duration when it falls on the grid).
        #[serde(default = "crate::api::shared::time::default_duration")]
        #[schema(default = 86400.0, minimum = 0.0)]
        pub duration_s: f64,
        /// Step between samples, seconds (the thesis: 119.6722 s, 720 frames a sidereal day).
        #[serde(default = "default_track_step")]
        #[schema(default = 120.0, exclusive_minimum = 0.0)]
        pub step_s: f64,
        /// Earth model for the latitudes and heights.
        #[serde(default)]
        pub earth: EarthName,
        /// Add one Point feature per sample with its time and alt_km (and with
        /// `split_by_illumination` its illumination and sunlit_fraction).
        #[serde(default)]
        pub points: bool,
        /// Draw the track as one MultiLineString feature per illumination state
        /// present ("sunlit", "penumbra", "umbra"), instead of one feature.
        #[serde(default)]
        pub split_by_illumination: bool,
    }
}

impl GroundTrackRequest {
    /// Checks the span; the start, if given. (The grid is built once the start
    /// is known, from the element set's epoch when absent.)
    fn check(&self) -> Result<Option<Instant>, ApiError> {
        if !(self.duration_s.is_finite() && self.duration_s >= 0.0) {
            return Err(ApiError::invalid(InputError::at("/duration_s", "must be a number of seconds ≥ 0")));
        }
        optional_time(self.start.as_deref(), "/start")
    }
}

/// Compute a ground track (View_SSP).
///
/// Sub-satellite points as an RFC 7946 FeatureCollection: one MultiLineString
/// feature cut at the antimeridian with the crossing point on both the +180 and
/// the −180 edge (so Leaflet, MapLibre and OpenLayers draw it as is), and with
/// `points: true` one Point feature per sample. The track feature's properties:
/// name, norad_id, start, stop, step_s, samples, model, earth,
/// earth_orientation, eop.
///
/// With `split_by_illumination: true` the track is one MultiLineString feature
/// per illumination state present, in the order "sunlit", "penumbra", "umbra"
/// (property `illumination`; `samples` counts that state's samples), each cut
/// at ±180°. The state of a sample is that of its sunlit fraction (the visible
/// part of the solar disc: 1 sunlit, 0 umbra, penumbra between; conical
/// shadow of `earth_shadow`'s Earth and a spherical Sun). Where the state changes between two
/// samples the line is split at the first sample of the new state, which both
/// parts hold, so the drawn track is continuous; the segment across the change
/// is drawn in the earlier state.
///
/// Every LineString of the track has at least two positions (RFC 7946 §3.1.4).
/// A track of one sample (`duration_s: 0`, or shorter than `step_s`) is still a
/// MultiLineString feature, with empty `coordinates` (allowed by RFC 7946 §3.1):
/// map libraries draw nothing and clients keep one geometry type to read; the
/// sample itself is there as a Point with `points: true`.
#[utoipa::path(post, path = "/v1/ground-track", tag = "geometry", operation_id = "compute_ground_track",
    request_body = GroundTrackRequest,
    responses((status = 200, description = "The track, in the `format` asked for",
        headers(("Content-Disposition" = String, description = "With a format other than json: `attachment; filename=\"ground-track-NORAD.kml\"` (or `.czml`)")),
        content(
        (GroundTrack = "application/geo+json"),
        (String = "application/vnd.google-earth.kml+xml", example = json!(crate::api::http::examples::ground_track_kml())),
        (Vec<crate::api::http::examples::CzmlPacket> = "application/vnd.cesium.czml+json", example = json!(crate::api::http::examples::ground_track_czml())),
    ))))]
pub async fn compute_ground_track(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<GroundTrackRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    let shadow = state.shadow(request.earth_shadow);
    compute(&state, Pool::Own, move |job| {
        let start = request.check()?;
        let (set, propagator) = request.source().propagator(job)?;
        let start = start.unwrap_or(set.epoch);
        let stop = stop_after(start, request.duration_s)?;
        let max = usize::try_from(job.limits().max_samples).unwrap_or(usize::MAX);
        let times = time_grid(start, stop, request.step_s, max).map_err(|e| ApiError::grid(&e, "/step_s"))?;
        let n = times.len() as u64;
        job.admit(
            propagator.sampling_work(n, start, stop),
            n * TRACK_SAMPLE_BYTES,
            "/duration_s",
            "ask for a shorter track, a longer step, or a start nearer the epoch",
        )?;
        let samples: Vec<(TrackSample, Option<f64>)> = if request.split_by_illumination {
            // Besides the samples admitted above, which stay admitted.
            let sun_nodes = SunTrack::node_count(start, stop);
            job.admit(
                Work::evaluations(sun_nodes),
                sun_nodes * crate::api::shared::lighting::SUN_NODE_BYTES,
                "/duration_s",
                "ask for a shorter track",
            )?;
            lit_ground_track(&propagator, &times, request.earth.into(), orientation, shadow)
                .map_err(|e| ApiError::propagation(&e, "/start"))?
                .into_iter()
                .map(|(sample, fraction)| (sample, Some(fraction)))
                .collect()
        } else {
            ground_track(&propagator, &times, request.earth.into(), orientation)
                .map_err(|e| ApiError::propagation(&e, "/start"))?
                .into_iter()
                .map(|sample| (sample, None))
                .collect()
        };
        crate::api::http::metrics::propagations(samples.len());
        let used = OrientationUsed::of_times(orientation, &times);
        let path: Vec<[f64; 2]> = samples.iter().map(|(s, _)| [s.lon_deg, s.lat_deg]).collect();
        let header = json!({
            "name": set.name(),
            "norad_id": set.norad_id(),
            "start": start.to_string(),
            "stop": samples.last().map_or(start, |(s, _)| s.time).to_string(),
            "step_s": request.step_s,
            "samples": samples.len(),
            "model": request.model,
            "earth": request.earth,
            "earth_orientation": used.earth_orientation,
            "eop": used.eop,
        });
        let lines: Vec<Line> = if request.split_by_illumination {
            let states: Vec<Illumination> = samples.iter().map(|(_, f)| Illumination::of(f.unwrap_or(1.0))).collect();
            let runs = runs_by_state(&path, &states);
            [Illumination::Sunlit, Illumination::Penumbra, Illumination::Umbra]
                .into_iter()
                .filter(|&state| states.contains(&state))
                .map(|state| {
                    let parts =
                        runs.iter().filter(|(s, _)| *s == state).flat_map(|(_, run)| split_at_antimeridian(run));
                    (Some(state), parts.collect(), states.iter().filter(|&&s| s == state).count())
                })
                .collect()
        } else {
            vec![(None, split_at_antimeridian(&path), samples.len())]
        };
        let shown = request.points;
        if let Some(format) = drawn(request.format) {
            let (name, norad_id) = (set.name().map(str::to_owned), set.norad_id());
            let data = properties(header).unwrap_or_default();
            let span = (start, samples.last().map_or(start, |(s, _)| s.time));
            return Ok(Encoded::file(format, &format!("ground-track-{norad_id}"), move |out| {
                let satellite = Satellite { name: name.as_deref(), norad_id };
                let lines: Vec<TrackLine> = lines
                    .iter()
                    .map(|(illumination, parts, _)| TrackLine { illumination: *illumination, parts })
                    .collect();
                let points = samples.into_iter().filter(|_| shown);
                if format == Format::Kml {
                    kml::ground_track(out, satellite, &data, span, &lines, points)
                } else {
                    czml::ground_track(out, satellite, &data, span, &lines, points)
                }
            }));
        }
        let tracks = lines.into_iter().map(|(state, parts, count)| {
            let mut own = header.clone();
            if let Some(state) = state {
                own["illumination"] = json!(IlluminationName::from(state));
                own["samples"] = json!(count);
            }
            Feature {
                geometry: Some(Geometry::new(GeometryValue::new_multi_line_string(parts))),
                properties: crate::formats::geojson::properties(own),
                ..Feature::default()
            }
        });
        // The points are made as they are written.
        let points = samples.into_iter().filter(move |_| shown).map(|(s, fraction)| {
            let mut own = json!({"time": s.time.to_string(), "alt_km": s.alt_km});
            if let Some(fraction) = fraction {
                own["illumination"] = json!(IlluminationName::from(Illumination::of(fraction)));
                own["sunlit_fraction"] = json!(fraction);
            }
            Feature {
                geometry: Some(Geometry::new(GeometryValue::new_point([s.lon_deg, s.lat_deg]))),
                properties: properties(own),
                ..Feature::default()
            }
        });
        let features: Vec<Feature> = tracks.collect();
        Ok(Encoded::geojson(LazyFeatureCollection::new(features.into_iter().chain(points), JsonObject::new())))
    })
    .await
}

/// A line of a ground track: its illumination state (when split by it), its
/// parts cut at ±180° and its number of samples.
type Line = (Option<Illumination>, Vec<Vec<LonLat>>, usize);

/// Working memory per track sample, bytes: its time, state, sample and
/// position in the cut line.
const TRACK_SAMPLE_BYTES: u64 = 256;

// The shapes of the GeoJSON answers, for the OpenAPI document: the handlers
// write them with the geojson crate, as their features are made.

/// A ground track: an RFC 7946 FeatureCollection of [`TrackFeature`]s, then,
/// with `points: true`, one [`TrackPointFeature`] per sample.
#[derive(ToSchema)]
pub struct GroundTrack {
    /// Always "FeatureCollection".
    pub r#type: FeatureCollectionType,
    /// The track (one feature, or one per illumination state), then the samples.
    pub features: Vec<GroundTrackFeature>,
}

/// A feature of a ground track.
#[derive(ToSchema)]
#[serde(untagged)]
pub enum GroundTrackFeature {
    /// The track, as a line.
    Track(TrackFeature),
    /// One sample, as a point.
    Sample(TrackPointFeature),
}

/// The track as a MultiLineString cut at ±180°.
#[derive(ToSchema)]
pub struct TrackFeature {
    /// Always "Feature".
    pub r#type: FeatureType,
    /// The sub-satellite points.
    pub geometry: MultiLineString,
    /// What the track is of.
    pub properties: TrackProperties,
}

/// The properties of a [`TrackFeature`].
#[derive(ToSchema)]
pub struct TrackProperties {
    /// Which satellite.
    #[serde(flatten)]
    pub satellite: SatelliteHeader,
    /// The first sample's time and the last's.
    #[serde(flatten)]
    pub span: Span,
    /// Step between samples, seconds.
    pub step_s: f64,
    /// Samples in the track (with `split_by_illumination`, in this state).
    pub samples: u64,
    /// The model used.
    pub model: ModelName,
    /// The Earth model used.
    pub earth: EarthName,
    /// The Earth orientation followed.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
    /// With `split_by_illumination`: the state this part of the track is drawn in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub illumination: Option<IlluminationName>,
}

/// One sample of the track, with `points: true`.
#[derive(ToSchema)]
pub struct TrackPointFeature {
    /// Always "Feature".
    pub r#type: FeatureType,
    /// The sub-satellite point.
    pub geometry: Point,
    /// The sample's time and height.
    pub properties: TrackPointProperties,
}

/// The properties of a [`TrackPointFeature`].
#[derive(ToSchema)]
pub struct TrackPointProperties {
    /// The sample's time, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// Height above the Earth model, km.
    pub alt_km: f64,
    /// With `split_by_illumination`: the sample's illumination state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub illumination: Option<IlluminationName>,
    /// With `split_by_illumination`: the visible part of the solar disc, [0, 1].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sunlit_fraction: Option<f64>,
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_ground_track))
}
