//! `POST /v1/conjunctions`: a catalog screened against itself, or
//! primaries against it, for close approaches.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::runtime::encoding::{Format, file_stamp};
use crate::api::shared::format::offered_formats;
use crate::api::shared::request::request;
use crate::api::shared::source::{CATALOG_SET_BYTES, CatalogErrorDto, HasCatalogSource};
use crate::api::shared::time::Window;
use crate::catalog::CatalogFailure;
use crate::config::Limits;
use crate::conjunction::{self, Assessment, Assumptions, Budget, Object, Party, ScreenError, Screening};
use crate::elements::CatalogEntry;
use crate::formats::geojson::LazySeq;
use crate::propagate::PropagationError;
use crate::time::Instant;

/// Iridium 33 and Cosmos 2251, the last public element sets before they
/// collided on 2009-02-10 near 16:56 UTC (as in Vallado's published MATLAB
/// conjunction example).
pub(crate) const IRIDIUM_COSMOS_2009: &str = "IRIDIUM 33\n\
1 24946U 97051C   09040.78448243  .00000153  00000-0  47668-4 0  9994\n\
2 24946  86.3994 121.7028 0002288  85.1644 274.9812 14.34219863597336\n\
COSMOS 2251\n\
1 22675U 93036A   09040.49834364 -.00000001  00000-0  95251-5 0  9996\n\
2 22675  74.0355  19.4646 0016027  98.7014 261.5952 14.31135643817415";

/// Working memory of one conjunction in the answer, bytes: its assessment
/// with two names and designators.
const ASSESSMENT_BYTES: u64 = 512;

request! {
    /// A conjunction screening of a catalog.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": IRIDIUM_COSMOS_2009,
        "start": "2009-02-10T12:00:00Z", "duration_s": 21600, "threshold_km": 5
    }))]
    pub struct ConjunctionsRequest {
        source: catalog,
        groups: [orientation, format(ConjunctionsFormat)],
        /// Start of the window, RFC 3339.
        pub start: String,
        /// Length of the window, seconds, at most max_conjunction_days (7 days by default).
        #[serde(default = "crate::api::shared::time::default_duration")]
        #[schema(default = 86400.0, minimum = 0.0, maximum = 604800.0)]
        pub duration_s: f64,
        /// The largest miss distance reported, km, in (0, 50].
        #[serde(default = "default_threshold")]
        #[schema(default = 5.0, exclusive_minimum = 0.0, maximum = 50.0)]
        pub threshold_km: f64,
        /// NORAD ids of the primaries, each screened against the whole catalog;
        /// absent: every object against every other. Each must be in the catalog.
        #[serde(default, deserialize_with = "crate::api::http::body::norad_ids")]
        #[schema(max_items = 20000)]
        pub primaries: Option<Vec<u64>>,
        /// Skip pairs launched together: international designators of one
        /// year and launch number (`1998-067A` and `1998-067B`). Sets without a
        /// designator are never skipped.
        #[serde(default)]
        pub exclude_same_launch: bool,
        /// The pair's combined hard-body radius, metres, in (0, 10000].
        #[serde(default = "default_hard_body_radius")]
        #[schema(default = 20.0, exclusive_minimum = 0.0, maximum = 10000.0)]
        pub hard_body_radius_m: f64,
        /// Each object's assumed 1-σ position error, km, radial, in-track,
        /// cross-track, each in (0, 100].
        #[serde(default = "default_sigma")]
        #[schema(default = json!([0.1, 0.3, 0.1]), min_items = 3, max_items = 3)]
        pub sigma_ric_km: Vec<f64>,
    }
}

fn default_threshold() -> f64 {
    5.0
}

fn default_hard_body_radius() -> f64 {
    20.0
}

fn default_sigma() -> Vec<f64> {
    vec![0.1, 0.3, 0.1]
}

offered_formats! {
    /// The encodings of a screening.
    pub enum ConjunctionsFormat {
        /// CSV (RFC 4180), one record per conjunction, TEME states, then the failed sets.
        Csv = "csv",
        /// CCSDS CDM 1.0 KVN (508.0-B-1), one message per conjunction, concatenated.
        Cdm = "cdm",
    }
}

/// A [`ConjunctionsRequest`] whose fields are checked.
struct CheckedConjunctions {
    start: Instant,
    stop: Instant,
    assumptions: Assumptions,
}

impl ConjunctionsRequest {
    /// Checks the window, the threshold and the assumptions against `limits`.
    fn check(&self, limits: &Limits) -> Result<CheckedConjunctions, ApiError> {
        let (start, stop) = Window::check_from(&self.start, self.duration_s, limits.max_conjunction_days)?;
        let within = |pointer: &str, value: f64, max: f64, unit: &str| {
            if value > 0.0 && value <= max {
                Ok(())
            } else {
                Err(ApiError::invalid(InputError::at(pointer, format!("must be in (0, {max}] {unit}, found {value}"))))
            }
        };
        within("/threshold_km", self.threshold_km, 50.0, "km")?;
        within("/hard_body_radius_m", self.hard_body_radius_m, 10_000.0, "m")?;
        let [r, i, c] = <[f64; 3]>::try_from(self.sigma_ric_km.as_slice()).map_err(|_| {
            ApiError::invalid(InputError::at(
                "/sigma_ric_km",
                format!("must be three numbers [radial, in-track, cross-track], found {}", self.sigma_ric_km.len()),
            ))
        })?;
        for (k, sigma) in [r, i, c].into_iter().enumerate() {
            within(&format!("/sigma_ric_km/{k}"), sigma, 100.0, "km")?;
        }
        Ok(CheckedConjunctions {
            start,
            stop,
            assumptions: Assumptions { sigma_ric_km: [r, i, c], hard_body_radius_km: self.hard_body_radius_m / 1e3 },
        })
    }
}

/// One object of a conjunction.
#[derive(Debug, Serialize, ToSchema)]
pub struct ConjunctionObjectDto {
    /// 0-based index of its set in the catalog.
    pub index: usize,
    /// NORAD catalog number.
    pub norad_id: u64,
    /// Its name, if the set had one.
    pub name: Option<String>,
    /// Its international designator, if the set had one.
    pub international_designator: Option<String>,
    /// TEME position at TCA, km.
    pub position_teme_km: [f64; 3],
    /// TEME velocity at TCA, km/s.
    pub velocity_teme_km_s: [f64; 3],
}

impl From<&Party> for ConjunctionObjectDto {
    fn from(party: &Party) -> Self {
        Self {
            index: party.index,
            norad_id: party.norad_id,
            name: party.name.clone(),
            international_designator: party.designator.clone(),
            position_teme_km: party.state.position_km.into(),
            velocity_teme_km_s: party.state.velocity_km_s.into(),
        }
    }
}

/// One close approach.
#[derive(Debug, Serialize, ToSchema)]
pub struct ConjunctionDto {
    /// Time of closest approach, to 0.1 ms.
    #[schema(format = DateTime)]
    pub tca: String,
    /// The distance at TCA, km.
    pub miss_distance_km: f64,
    /// |v₂ − v₁| at TCA, km/s.
    pub relative_speed_km_s: f64,
    /// The secondary relative to the primary in the primary's radial,
    /// in-track, cross-track frame, km.
    pub miss_ric_km: [f64; 3],
    /// Foster's 2-D probability of collision: the combined assumed
    /// covariance integrated over the hard-body circle in the encounter plane.
    pub probability: f64,
    /// Alfano's maximum probability: the largest over the combined
    /// covariance scaled by any s > 0 (1 when the miss is within the hard body).
    pub max_probability: f64,
    /// The primary: with `primaries`, the one that is; otherwise (or when both
    /// are) the lower NORAD id.
    pub primary: ConjunctionObjectDto,
    /// The secondary.
    pub secondary: ConjunctionObjectDto,
}

impl From<&Assessment> for ConjunctionDto {
    fn from(a: &Assessment) -> Self {
        Self {
            tca: a.tca.to_rfc3339_tenth_millis(),
            miss_distance_km: a.miss_km,
            relative_speed_km_s: a.relative_speed_km_s,
            miss_ric_km: a.miss_ric_km.into(),
            probability: a.probability,
            max_probability: a.max_probability,
            primary: (&a.primary).into(),
            secondary: (&a.secondary).into(),
        }
    }
}

/// The conjunctions of a catalog in the window.
#[derive(Debug, Serialize, ToSchema)]
pub struct ConjunctionsResponse {
    /// Window start.
    #[schema(format = DateTime)]
    pub start: String,
    /// Window end.
    #[schema(format = DateTime)]
    pub stop: String,
    /// The threshold, km.
    pub threshold_km: f64,
    /// The objects screened (sets that read and propagated through the window).
    pub objects: usize,
    /// The conjunctions, by TCA.
    pub conjunctions: Vec<ConjunctionDto>,
    /// The sets that were not screened (parse errors, decay or divergence
    /// inside the window, a window too far from their epoch), by index.
    pub errors: Vec<CatalogErrorDto>,
}

/// What [`ConjunctionsResponse`] documents, written as its conjunctions are.
#[derive(Serialize)]
#[serde(bound = "")]
struct ConjunctionsBody<I: Iterator<Item = ConjunctionDto>> {
    start: String,
    stop: String,
    threshold_km: f64,
    objects: usize,
    conjunctions: LazySeq<I>,
    errors: Vec<CatalogErrorDto>,
}

/// The catalog's sets as objects to screen, each with its entry's place in
/// `entries`, and the sets that are none.
fn objects(
    entries: &[CatalogEntry],
    source: &crate::catalog::CatalogOptions,
) -> (Vec<(usize, Object)>, Vec<CatalogFailure>) {
    use rayon::prelude::*;
    let built: Vec<Result<(usize, Object), CatalogFailure>> = entries
        .par_iter()
        .enumerate()
        .map(|(place, entry)| {
            let failure = |reason: String| CatalogFailure { index: entry.index, line: entry.first_line, reason };
            let set = entry.result.as_ref().map_err(|e| failure(e.to_string()))?;
            let propagator = source.propagator(set).map_err(|e| failure(e.to_string()))?;
            Ok((place, Object::new(set, propagator)))
        })
        .collect();
    let mut objects = Vec::with_capacity(built.len());
    let mut failures = Vec::new();
    for result in built {
        match result {
            Ok(object) => objects.push(object),
            Err(failure) => failures.push(failure),
        }
    }
    (objects, failures)
}

/// Screen a catalog for conjunctions (close approaches).
///
/// Every local minimum of the distance between two objects' SGP4 positions at
/// most `threshold_km`, strictly inside the window: all against all, or
/// `primaries` against the whole catalog. The screening propagates every
/// object at 60 s knots, keeps the pairs whose paths between two knots can come
/// within the threshold (a grid of the paths' bounding boxes, grown by how far
/// a path can leave its chord), and finds each minimum of those by a 10 s scan
/// and Brent's method to 10 µs; nothing at or under the threshold that a 10 s
/// scan with refinement finds is missed (docs/conventions.md, "Conjunctions").
/// The 8,109-object catalog for a day takes about 10 s on two cores.
///
/// Each conjunction has its TCA, miss distance, relative speed, the miss
/// vector in the primary's radial/in-track/cross-track frame, both TEME
/// states, and the probabilities under the assumed covariances
/// (`sigma_ric_km`, diagonal in each object's own frame) and
/// `hard_body_radius_m`. Two sets with one NORAD id are one object (never a
/// pair). Sets that fail — parse errors, decay inside the window — are listed
/// in `errors` and not screened.
///
/// Bounds: the knots (every object at every knot, SDP4's resonance walks
/// included) are counted against max_conjunction_work (in place of max_work)
/// before the screening starts; what remains of it is the budget of the sieve's pair tests and the
/// refinement, and a catalog denser than that (objects crowding together, as
/// copies of one set do) is refused with 422 when it reaches it. At most
/// 100,000 conjunctions.
#[utoipa::path(post, path = "/v1/conjunctions", tag = "propagation", operation_id = "compute_conjunctions",
    request_body = ConjunctionsRequest,
    responses((status = 200, description = "The conjunctions, in the `format` asked for",
        headers(("Content-Disposition" = String, description = "With a format other than json: `attachment; filename=\"conjunctions-START.csv\"` (or `.cdm`)")),
        content(
            (ConjunctionsResponse = "application/json"),
            (String = "text/csv"),
            (String = "text/plain"),
        ))))]
pub async fn compute_conjunctions(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<ConjunctionsRequest>,
) -> Result<Response, ApiError> {
    // The CDM's ITRF states follow it; the JSON and CSV states are TEME.
    let orientation = state.orientation(request.earth_orientation);
    compute(&state, Pool::Catalog, move |job| {
        let CheckedConjunctions { start, stop, assumptions } = request.check(job.limits())?;
        let limit = job.limits().max_conjunction_work;
        job.set_work_limit(limit);
        let source = request.catalog_source();
        let entries = source.entries(job)?;
        let options = source.options(job);
        let (objects, mut failures) = objects(&entries, &options);
        let primaries = match &request.primaries {
            None => None,
            Some(ids) => {
                let mut by_id: std::collections::HashMap<u64, Vec<usize>> = std::collections::HashMap::new();
                for (position, (_, object)) in objects.iter().enumerate() {
                    by_id.entry(object.norad_id).or_default().push(position);
                }
                let mut primary = vec![false; objects.len()];
                for (k, id) in ids.iter().enumerate() {
                    let positions = by_id.get(id).ok_or_else(|| {
                        ApiError::invalid(InputError::at(
                            format!("/primaries/{k}"),
                            format!("{id} is not in the catalog (or its set did not read: see the catalog's errors)"),
                        ))
                    })?;
                    for &position in positions {
                        primary[position] = true;
                    }
                }
                Some(primary)
            }
        };
        let duration_s = stop.seconds_since(start);
        let (indices, screened): (Vec<usize>, Vec<Object>) = objects.into_iter().unzip();
        let knots = conjunction::knots_work(&screened, start, duration_s);
        let threads = rayon::current_num_threads();
        let fit = "shorten the window, split the catalog, or give primaries";
        job.admit(
            knots,
            entries.len() as u64 * CATALOG_SET_BYTES
                + conjunction::screening_memory_bytes(screened.len(), threads)
                + conjunction::MAX_CONJUNCTIONS as u64 * ASSESSMENT_BYTES,
            source.pointer(),
            fit,
        )?;
        // The rest of max_work is the sieve's and the refinement's.
        let rest = job.remaining_work();
        job.admit(rest, 0, source.pointer(), fit)?;
        let screening = Screening {
            start,
            duration_s,
            threshold_km: request.threshold_km,
            primaries,
            exclude_same_launch: request.exclude_same_launch,
            assumptions,
            budget: Budget::from_work(rest),
            cancel: job.cancel(),
        };
        let found = conjunction::screen(&screened, &screening).map_err(|error| match error {
            ScreenError::Cancelled => ApiError::propagation(&PropagationError::Cancelled, "/start"),
            ScreenError::TooDense { .. } => ApiError::too_costly(
                source.pointer(),
                format!(
                    "{error}; the budget is what --max-conjunction-work leaves after the knots: {fit}, or raise it"
                ),
            ),
            ScreenError::TooMany { .. } => {
                ApiError::too_costly("/threshold_km", format!("{error}: lower threshold_km or shorten the window"))
            }
        })?;
        crate::api::http::metrics::propagations(screened.len() * (conjunction::intervals(duration_s) as usize + 1));
        let entry = |position: usize| &entries[indices[position]];
        let party = |position: usize, state| {
            let set = entry(position).result.as_ref().ok();
            Party {
                index: entry(position).index,
                norad_id: screened[position].norad_id,
                name: set.and_then(|s| s.name()).map(str::to_owned),
                designator: set.and_then(|s| s.elements.international_designator.clone()),
                state,
            }
        };
        let assessments: Vec<Assessment> = found.conjunctions.iter().map(|c| Assessment::new(c, party)).collect();
        for (position, error) in &found.failed {
            let entry = entry(*position);
            failures.push(CatalogFailure { index: entry.index, line: entry.first_line, reason: error.to_string() });
        }
        failures.sort_by_key(|failure| failure.index);
        let stem = format!("conjunctions-{}", file_stamp(start));
        match request.format {
            ConjunctionsFormat::Csv => Ok(Encoded::file(Format::Csv, &stem, move |out| {
                crate::formats::csv::conjunctions(out, assessments.iter(), &failures)
            })),
            ConjunctionsFormat::Cdm => {
                let created = crate::api::runtime::encoding::now();
                Ok(Encoded::file(Format::Cdm, &stem, move |out| {
                    crate::formats::cdm::conjunctions(out, created, &assumptions, orientation, assessments.iter())
                }))
            }
            ConjunctionsFormat::Json => {
                let objects = screened.len() - found.failed.len();
                Ok(Encoded::json(ConjunctionsBody {
                    start: start.to_string(),
                    stop: stop.to_string(),
                    threshold_km: request.threshold_km,
                    objects,
                    conjunctions: LazySeq::new(assessments.into_iter().map(|a| ConjunctionDto::from(&a))),
                    errors: failures.into_iter().map(CatalogErrorDto::from).collect(),
                }))
            }
        }
    })
    .await
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_conjunctions))
}
