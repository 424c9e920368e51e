//! The orbit source every compute request carries: `tle` or `omm`, `model` and
//! `strict`, and the shared DTOs for times and Earth models.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::Job;
use crate::catalog::CatalogFailure;
use crate::catalog::CatalogOptions;
use crate::elements::{
    CatalogEntry, CatalogError, ElementSet, OmmSource, ReadLimits, parse_memory_bytes, parse_omm, parse_tle,
    parse_work, read_catalog, read_omm,
};
use crate::frames::Earth;
use crate::propagate::{Model, Opsmode, Propagator, StateVector};
use crate::time::Instant;
use crate::work::Work;

/// The propagation model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum ModelName {
    /// SGP4/SDP4 (WGS72 constants, AFSPC compatibility mode), as python-sgp4 and
    /// Vallado's verification output.
    #[default]
    Sgp4,
    /// The thesis' two-body model: mean elements taken as osculating,
    /// μ = 398600.4418 km³/s², no perturbations.
    Kepler,
}

impl From<ModelName> for Model {
    fn from(model: ModelName) -> Self {
        match model {
            ModelName::Sgp4 => Model::Sgp4,
            ModelName::Kepler => Model::Kepler,
        }
    }
}

/// SGP4's operation mode (Vallado's `opsmode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize, ToSchema)]
pub enum OpsmodeName {
    /// AFSPC compatibility (`'a'`).
    #[default]
    #[serde(rename = "a")]
    Afspc,
    /// Improved (`'i'`): python-sgp4's default and the mode of Vallado's tcppver.out.
    #[serde(rename = "i")]
    Improved,
}

impl From<OpsmodeName> for Opsmode {
    fn from(mode: OpsmodeName) -> Self {
        match mode {
            OpsmodeName::Afspc => Opsmode::Afspc,
            OpsmodeName::Improved => Opsmode::Improved,
        }
    }
}

/// The Earth model for latitudes, heights and the local vertical.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum EarthName {
    /// WGS84 ellipsoid: geodetic latitude, ellipsoidal height.
    #[default]
    Wgs84,
    /// The thesis' sphere (R = 6378.137 km): geocentric latitude.
    Sphere,
}

impl From<EarthName> for Earth {
    fn from(earth: EarthName) -> Self {
        match earth {
            EarthName::Wgs84 => Earth::Wgs84,
            EarthName::Sphere => Earth::Sphere,
        }
    }
}

/// The ISS in July 2023, for the schemas' examples.
pub(crate) const ISS_2023: &str = "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
/// A Molniya orbit of July 2023, for the catalog examples.
pub(crate) const MERIDIAN_7_2023: &str = "MERIDIAN 7\n1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";
/// The ISS in September 2008, for the schemas' examples.
pub(crate) const ISS_2008: &str = "ISS (ZARYA)\n1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927\n2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";

pub(crate) fn default_strict() -> bool {
    true
}

/// The orbit-source fields of a request.
#[derive(Debug, Clone, Copy)]
pub struct SourceRef<'a> {
    /// TLE text.
    pub tle: Option<&'a str>,
    /// OMM.
    pub omm: Option<&'a OmmField>,
    /// Model.
    pub model: ModelName,
    /// Strict TLE parsing.
    pub strict: bool,
    /// SGP4 operation mode.
    pub opsmode: OpsmodeName,
}

/// Requests that carry an orbit source.
pub trait HasOrbitSource {
    /// The request's orbit-source fields.
    fn source(&self) -> SourceRef<'_>;
}

impl SourceRef<'_> {
    /// The element set, from exactly one of `tle` and `omm`.
    ///
    /// # Errors
    /// 422 naming `/tle` (line, columns) or `/omm/KEY`.
    pub fn element_set(&self) -> Result<ElementSet, ApiError> {
        match (self.tle, self.omm) {
            (Some(tle), None) => parse_tle(tle, self.strict).map_err(|e| ApiError::element_set("/tle", &e)),
            (None, Some(omm)) => one_omm(omm),
            (Some(_), Some(_)) => {
                Err(ApiError::invalid(InputError::at("", "give exactly one of tle and omm, not both")))
            }
            (None, None) => Err(ApiError::invalid(InputError::at(
                "",
                "an orbit source is required: give tle (TLE or 3LE text) or omm (a CelesTrak OMM object)",
            ))),
        }
    }

    /// The element set and a propagator for it, bounded to the job's
    /// `max_days_from_epoch` and stopped by the job's token.
    ///
    /// # Errors
    /// As [`SourceRef::element_set`], and 422 when the model rejects the elements.
    pub fn propagator(&self, job: &Job) -> Result<(ElementSet, Propagator), ApiError> {
        let set = self.element_set()?;
        let pointer = if self.tle.is_some() { "/tle" } else { "/omm" };
        let propagator = Propagator::new(&set, self.model.into())
            .map_err(|e| ApiError::propagation(&e, pointer))?
            .with_opsmode(self.opsmode.into())
            .with_max_days_from_epoch(job.limits().max_days_from_epoch as f64)
            .with_cancel(job.cancel());
        Ok((set, propagator))
    }
}

/// The one record of an `omm` that must hold one element set, from its JSON
/// text.
///
/// # Errors
/// 422 naming the record's key (`/omm/KEY`, `/omm/0/KEY` in an array, `/omm`
/// with the line in text), or `/omm` when there is not exactly one record.
fn one_omm(omm: &OmmField) -> Result<ElementSet, ApiError> {
    if let OmmField::Object(object) = omm {
        return parse_omm(object).map_err(|e| ApiError::element_set("/omm", &e));
    }
    let wrong_count = |count: String| {
        ApiError::invalid(InputError::at(
            "/omm",
            format!(
                "{count} OMM records; this operation takes one element set (send catalogs to /v1/positions or \
                 /v1/catalog-passes)"
            ),
        ))
    };
    // Two are enough to tell one from many: the rest are never read.
    let limits = ReadLimits { max_sets: 2, ..ReadLimits::unbounded() };
    let mut entries = match read_omm(omm.source(), limits) {
        Ok(entries) => entries,
        Err(CatalogError::TooManySets { limit }) => return Err(wrong_count(format!("more than {limit}"))),
        Err(error) => return Err(catalog_error("/omm", &error)),
    };
    if entries.len() != 1 {
        return Err(wrong_count(entries.len().to_string()));
    }
    let pointer = if matches!(omm, OmmField::Items(_)) { "/omm/0" } else { "/omm" };
    entries.remove(0).result.map_err(|e| ApiError::element_set(pointer, &e))
}

/// The answer to a catalog that was not read, at `pointer`.
fn catalog_error(pointer: &str, error: &CatalogError) -> ApiError {
    match error {
        CatalogError::Unreadable(error) => ApiError::element_set(pointer, error),
        CatalogError::TooManySets { limit } => ApiError::invalid(InputError::at(
            pointer,
            format!("more than {limit} element sets; the limit is {limit}: split the catalog"),
        )),
        // Whoever compute() answers (on a timeout) gets its own 503.
        CatalogError::Cancelled => ApiError::unavailable(error.to_string(), 1),
    }
}

/// The catalog fields of a request.
#[derive(Debug, Clone, Copy)]
pub struct CatalogRef<'a> {
    /// The catalog as TLE text.
    pub tle: Option<&'a str>,
    /// The catalog as OMM.
    pub omm: Option<&'a OmmField>,
    /// Model.
    pub model: ModelName,
    /// Strict TLE parsing.
    pub strict: bool,
    /// SGP4 operation mode.
    pub opsmode: OpsmodeName,
}

/// Requests that carry a catalog.
pub trait HasCatalogSource {
    /// The request's catalog fields.
    fn catalog_source(&self) -> CatalogRef<'_>;
}

impl CatalogRef<'_> {
    /// The sets of the catalog, within the limit on their number, read in the
    /// job: the parse's work and memory ([`parse_work`],
    /// [`parse_memory_bytes`], from the text's length) are admitted before it
    /// starts, and stay admitted with the entries; it stops at the set past
    /// `max_catalog_sets`, and when the job is cancelled.
    ///
    /// # Errors
    /// 422 when not exactly one of `tle` and `omm` is given, when `omm` cannot
    /// be read, or at the source when there are no sets or more than
    /// `max_catalog_sets`; as [`Job::admit`].
    pub fn entries(&self, job: &mut Job) -> Result<Vec<CatalogEntry>, ApiError> {
        let text_len = match (self.tle, self.omm) {
            (Some(tle), None) => tle.len(),
            (None, Some(omm)) => omm.text_len(),
            _ => 0,
        };
        let max_sets = usize::try_from(job.limits().max_catalog_sets).unwrap_or(usize::MAX);
        job.admit(parse_work(text_len), parse_memory_bytes(text_len, max_sets), self.pointer(), "split the catalog")?;
        let limits = ReadLimits { max_sets, cancel: job.cancel() };
        let read = match (self.tle, self.omm) {
            (Some(tle), None) => read_catalog(tle, self.strict, limits),
            (None, Some(omm)) => read_omm(omm.source(), limits),
            (Some(_), Some(_)) => {
                return Err(ApiError::invalid(InputError::at("", "give exactly one of tle and omm, not both")));
            }
            (None, None) => {
                return Err(ApiError::invalid(InputError::at(
                    "",
                    "a catalog is required: give tle (TLE or 3LE text) or omm (OMM JSON, KVN, XML or CSV)",
                )));
            }
        };
        let entries = read.map_err(|error| catalog_error(self.pointer(), &error))?;
        count_within(
            entries.len(),
            job.limits().max_catalog_sets,
            self.pointer(),
            "element sets",
            "no element sets found",
        )?;
        Ok(entries)
    }

    /// Where the catalog is in the request: `/tle` or `/omm`.
    pub fn pointer(&self) -> &'static str {
        if self.omm.is_some() { "/omm" } else { "/tle" }
    }

    /// How the job propagates the catalog's sets: the model, the mode, the span
    /// limit and the job's token.
    pub fn options(&self, job: &Job) -> CatalogOptions {
        CatalogOptions {
            model: self.model.into(),
            opsmode: self.opsmode.into(),
            max_days_from_epoch: job.limits().max_days_from_epoch as f64,
            cancel: job.cancel(),
        }
    }
}

/// Checks that a list at `pointer` has `len` items, at least one and at most
/// `max`; `counted` names them after their number, `none` says there are none.
///
/// # Errors
/// 422 at `pointer`.
pub fn count_within(len: usize, max: u64, pointer: &str, counted: &str, none: &str) -> Result<(), ApiError> {
    let max = usize::try_from(max).unwrap_or(usize::MAX);
    if len > max {
        return Err(ApiError::invalid(InputError::at(pointer, format!("{len} {counted}; the limit is {max}"))));
    }
    if len == 0 {
        return Err(ApiError::invalid(InputError::at(pointer, none)));
    }
    Ok(())
}

/// The state at `time` (`/time`), admitted as one propagation plus `extra` work.
///
/// # Errors
/// As [`Job::admit`], and 422 when the propagation fails.
pub fn state_at(job: &mut Job, propagator: &Propagator, time: Instant, extra: Work) -> Result<StateVector, ApiError> {
    job.admit(propagator.sampling_work(1, time, time) + extra, 0, "/time", "ask for a time nearer the epoch")?;
    let state = propagator.at(time).map_err(|e| ApiError::propagation(&e, "/time"))?;
    crate::api::http::metrics::propagations(1);
    Ok(state)
}

/// A request's `omm` as it is read from the body: an object's JSON text, an
/// array's items as their JSON texts (at most max_catalog_sets, refused at
/// the one past it), or a string's text, decoded once; its records are read
/// in the request's work ([`OmmField::source`]).
#[derive(Debug)]
pub enum OmmField {
    /// One OMM JSON object, as written.
    Object(Box<str>),
    /// The items of a JSON array, as written.
    Items(Vec<Box<serde_json::value::RawValue>>),
    /// A string: KVN, XML or CSV.
    Text(String),
    /// Any other JSON value, as written (refused when read).
    Other(String),
}

impl OmmField {
    /// What the library's reader takes.
    pub fn source(&self) -> OmmSource<'_> {
        match self {
            OmmField::Object(object) => OmmSource::Object(object),
            OmmField::Items(items) => OmmSource::Items(items),
            OmmField::Text(text) => OmmSource::Text(text),
            OmmField::Other(json) => OmmSource::Other(json),
        }
    }

    /// The length of the text its records are read from, bytes.
    pub fn text_len(&self) -> usize {
        match self {
            OmmField::Object(object) => object.len(),
            OmmField::Items(items) => items.iter().map(|item| item.get().len() + 1).sum(),
            OmmField::Text(text) => text.len(),
            OmmField::Other(json) => json.len(),
        }
    }
}

impl<'de> Deserialize<'de> for OmmField {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(OmmVisitor)
    }
}

struct OmmVisitor;

impl<'de> serde::de::Visitor<'de> for OmmVisitor {
    type Value = OmmField;

    fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
        formatter.write_str("an OMM JSON object, an array of them, or a string of KVN, XML or CSV")
    }

    fn visit_str<E>(self, text: &str) -> Result<OmmField, E> {
        Ok(OmmField::Text(text.to_owned()))
    }

    fn visit_string<E>(self, text: String) -> Result<OmmField, E> {
        Ok(OmmField::Text(text))
    }

    fn visit_bool<E>(self, value: bool) -> Result<OmmField, E> {
        Ok(OmmField::Other(value.to_string()))
    }

    fn visit_i64<E>(self, value: i64) -> Result<OmmField, E> {
        Ok(OmmField::Other(value.to_string()))
    }

    fn visit_u64<E>(self, value: u64) -> Result<OmmField, E> {
        Ok(OmmField::Other(value.to_string()))
    }

    fn visit_f64<E>(self, value: f64) -> Result<OmmField, E> {
        Ok(OmmField::Other(value.to_string()))
    }

    /// The items as written, unread: each is a record read in the work.
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<OmmField, A::Error> {
        let max = crate::api::http::body::parsing_limit(|limits| limits.max_catalog_sets);
        let mut items = Vec::new();
        while let Some(item) = seq.next_element::<Box<serde_json::value::RawValue>>()? {
            if items.len() == max {
                return Err(serde::de::Error::custom(format_args!(
                    "more than {max} element sets; the limit is {max}: split the catalog"
                )));
            }
            items.push(item);
        }
        Ok(OmmField::Items(items))
    }

    /// The object written out again as it came, key by key (a key given
    /// twice stays twice, for the reader to refuse): no longer than the body.
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<OmmField, A::Error> {
        let mut object = String::from("{");
        while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
            let value = map.next_value::<Box<serde_json::value::RawValue>>()?;
            if object.len() > 1 {
                object.push(',');
            }
            object.push_str(&serde_json::to_string(&key).map_err(serde::de::Error::custom)?);
            object.push(':');
            object.push_str(value.get());
        }
        object.push('}');
        Ok(OmmField::Object(object.into_boxed_str()))
    }
}

/// Working memory per set of a catalog, bytes: its text, parsed set and propagator.
pub const CATALOG_SET_BYTES: u64 = 4 * 1024;

/// A set of a catalog that gave no answer.
#[derive(Debug, Serialize, ToSchema)]
pub struct CatalogErrorDto {
    /// 0-based index of the set in the catalog.
    pub index: usize,
    /// 1-based line of the set's first line in `tle` or in `omm` text (absent
    /// for a record of a JSON array).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// Why: the parse error, or the propagation error (decay, divergence, span).
    pub reason: String,
}

impl From<CatalogFailure> for CatalogErrorDto {
    fn from(failure: CatalogFailure) -> Self {
        Self { index: failure.index, line: failure.line, reason: failure.reason }
    }
}
