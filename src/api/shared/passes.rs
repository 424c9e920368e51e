//! Passes as the answers give them: one pass with its visibility and
//! tracking table, and the pass schedules in CSV and iCalendar.

use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::Encoded;
use crate::api::runtime::encoding::{Format, now};
use crate::api::shared::format::offered_formats;
use crate::api::shared::observer::Observer;
use crate::api::shared::radio::{DopplerDto, LinkTuningDto, Links, RetuneDto};
use crate::api::shared::time::pass_time;
use crate::catalog::CatalogFailure;
use crate::formats::csv::{self, PassColumns, PassRecord};
use crate::formats::ics;
use crate::passes::{
    Mode, Pass, PassFilter, Refraction, RotatorPlan, Track, Visibility, VisibilityType, VisibleWindow,
};
use crate::time::Instant;
use serde::Serialize;
use utoipa::ToSchema;

offered_formats! {
    /// The encodings of a pass schedule (`/v1/passes` and `/v1/catalog-passes`).
    pub enum PassesFormat {
        /// CSV (RFC 4180), one record per pass, the units in the header's names.
        Csv = "csv",
        /// iCalendar (RFC 5545), one event per pass from AOS to LOS.
        Ics = "ics",
    }
}

/// The pass filters of a search, checked: `min_max_elevation_deg` in [0, 90]
/// and `min_duration_s` at least 0.
///
/// # Errors
/// 422 naming the field.
pub fn pass_filter(min_max_elevation_deg: Option<f64>, min_duration_s: Option<f64>) -> Result<PassFilter, ApiError> {
    if let Some(least) = min_max_elevation_deg.filter(|least| !(0.0..=90.0).contains(least)) {
        return Err(ApiError::invalid(InputError::at(
            "/min_max_elevation_deg",
            format!("must be in [0, 90] degrees, found {least}"),
        )));
    }
    if let Some(least) = min_duration_s.filter(|&least| least < 0.0) {
        return Err(ApiError::invalid(InputError::at(
            "/min_duration_s",
            format!("must be at least 0 s, found {least}"),
        )));
    }
    Ok(PassFilter { min_max_elevation_deg, min_duration_s })
}

/// One sample of a pass's tracking table, or of a track stream.
#[derive(Debug, Serialize, ToSchema)]
pub struct TrackSampleDto {
    /// The time, RFC 3339 UTC: in a tracking table the first is the pass's
    /// `aos` and the last its `los`, the same text; in a stream, the tick's
    /// (start + k / rate_hz), or AOS's or LOS's. Times on the 0.1 ms grid
    /// have four decimals of a second, as pass times; others all the digits
    /// they need.
    #[schema(format = DateTime)]
    pub time: String,
    /// Azimuth from north through east, degrees in [0, 360).
    pub azimuth_deg: f64,
    /// Elevation above the local horizontal, degrees: the apparent one with
    /// the station's `refraction`.
    pub elevation_deg: f64,
    /// With the station's `refraction`: the geometric elevation, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geometric_elevation_deg: Option<f64>,
    /// Distance, km.
    pub range_km: f64,
    /// Rate of change of the distance, km/s (positive receding).
    pub range_rate_km_s: f64,
    /// With `frequency_hz`: the Doppler of the link.
    #[serde(flatten)]
    pub doppler: DopplerDto,
    /// With `links`: each link's tuning, in the request's order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub links: Option<Vec<LinkTuningDto>>,
    /// With the station's `rotator`: the azimuth command, degrees inside its
    /// `azimuth_range_deg` (continuous through the pass, but at a stop the
    /// pass's `rotator.crosses_stop` names).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotator_azimuth_deg: Option<f64>,
    /// With the station's `rotator`: the elevation command, degrees inside
    /// its `elevation_range_deg` (past 90 on a flip mount, looking back over
    /// the zenith).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotator_elevation_deg: Option<f64>,
    /// With the station's `rotator`: the angle between the satellite and the
    /// command, degrees (0 but in `overhead` mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pointing_error_deg: Option<f64>,
}

/// How a pass is tracked by the station's rotator.
#[derive(Debug, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum RotatorModeDto {
    /// The satellite's direction, its azimuth unwrapped through the pass plus `wrap_deg`.
    Normal,
    /// Flip mounts: (azimuth + 180° + `wrap_deg`, 180° − elevation), where no normal wrap fits.
    Flip,
    /// Flip mounts, passes reaching `overhead_above_deg`: the azimuth held, the
    /// elevation the satellite's projection on the vertical half-plane through
    /// it and the zenith (0 to 180); a pointing error of about 90° − the
    /// highest elevation, without the azimuth's spin at the zenith.
    Overhead,
}

/// A pass's rotator summary.
#[derive(Debug, Serialize, ToSchema)]
pub struct RotatorPassDto {
    /// The mode.
    pub mode: RotatorModeDto,
    /// The multiple of 360° added to the azimuth (normal: to the satellite's
    /// azimuth unwrapped from AOS's in [0, 360); flip: to that plus 180°;
    /// overhead: to the held azimuth in [0, 360)), chosen among those that
    /// keep the pass inside the range as the nearest (larger axis travel) to
    /// park or the previous pass's last command; the least without either.
    pub wrap_deg: f64,
    /// No mode keeps the pass inside the ranges: the command jumps by 360° at
    /// the stop, and the pass is not feasible.
    pub crosses_stop: bool,
    /// The largest `pointing_error_deg` of the pass, degrees.
    pub max_pointing_error_deg: f64,
    /// The slew from park (or the previous pass's last command) to the AOS
    /// command at `max_rate_deg_s`, the slower axis', seconds: 0 without
    /// rates, or for a first pass without park.
    pub slew_s: f64,
    /// When the slew starts: AOS − `slew_s`, RFC 3339.
    #[schema(format = DateTime)]
    pub slew_start: String,
    /// The largest angle between the satellite and a rotator that starts at
    /// the AOS command and at each track step moves each axis toward the
    /// command by at most its rate × the step, degrees
    /// (`max_pointing_error_deg` without rates).
    pub max_lag_deg: f64,
    /// `max_lag_deg` within `tolerance_deg`, and no stop crossed.
    pub feasible: bool,
}

impl From<&RotatorPlan> for RotatorPassDto {
    fn from(plan: &RotatorPlan) -> Self {
        Self {
            mode: match plan.mode {
                Mode::Normal => RotatorModeDto::Normal,
                Mode::Flip => RotatorModeDto::Flip,
                Mode::Overhead => RotatorModeDto::Overhead,
            },
            wrap_deg: plan.wrap_deg,
            crosses_stop: plan.crosses_stop,
            max_pointing_error_deg: plan.max_pointing_error_deg,
            slew_s: plan.slew_s,
            slew_start: plan.slew_start.to_string(),
            max_lag_deg: plan.max_lag_deg,
            feasible: plan.feasible,
        }
    }
}

/// One pass.
#[derive(Debug, Serialize, ToSchema)]
pub struct PassDto {
    /// With `observers`: the `id` of the station the pass is over.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub station_id: Option<String>,
    /// Acquisition of signal (elevation rising through the threshold), RFC 3339 to
    /// 0.1 ms (four decimals of a second), as are `tca` and `los`; the window
    /// start for a pass in progress then.
    #[schema(format = DateTime)]
    pub aos: String,
    /// Time of the greatest elevation.
    #[schema(format = DateTime)]
    pub tca: String,
    /// Loss of signal (elevation falling through the threshold); the window end for a
    /// pass still in progress then.
    #[schema(format = DateTime)]
    pub los: String,
    /// The greatest elevation, degrees: the apparent one with the station's
    /// `refraction`.
    pub max_elevation_deg: f64,
    /// Azimuth at AOS, degrees from north through east.
    pub aos_azimuth_deg: f64,
    /// Azimuth at TCA, degrees.
    pub tca_azimuth_deg: f64,
    /// Azimuth at LOS, degrees.
    pub los_azimuth_deg: f64,
    /// LOS − AOS, seconds.
    pub duration_s: f64,
    /// The pass was already in progress at the window start.
    pub aos_at_window_start: bool,
    /// The pass was still in progress at the window end.
    pub los_at_window_end: bool,
    /// How it can be seen by eye (every pass of `/v1/passes` and
    /// `/v1/catalog-passes` has it).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(required = true, nullable = false)]
    pub visibility: Option<VisibilityDto>,
    /// With `track_step_s`: the largest |dA/dt| of the azimuth A over the pass,
    /// degrees per second. It is analytic, (n·ė − e·ṅ)/(e² + n²) from the line
    /// of sight's east and north components and their rates, and its maximum is
    /// refined between samples (Brent's search around the fastest sample and
    /// around TCA, to 1e-3 s), so it does not depend on the step. It grows
    /// without bound as a pass nears the zenith: an az-el rotator slewing
    /// slower than this loses the satellite there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_azimuth_rate_deg_s: Option<f64>,
    /// With `track_step_s`: the tracking table, from `aos` to `los` at the
    /// step, both ends included (the last interval the shorter).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track: Option<Vec<TrackSampleDto>>,
    /// With `track_step_s` and the station's `rotator`: how it tracks the pass.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotator: Option<RotatorPassDto>,
    /// With `links` and `retune_hz`: the radio's retune commands, in time
    /// order (those at the same time in the links' order).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub retune: Option<Vec<RetuneDto>>,
}

impl TrackSampleDto {
    /// The sample at `time` of what a station sees, `look`: its elevation
    /// refracted by `refraction`, the Doppler at `frequency_hz` or the
    /// `links`' tunings, and the rotator's `command`.
    pub fn new(
        time: Instant,
        look: &crate::frames::LookAngles,
        refraction: Refraction,
        frequency_hz: Option<f64>,
        links: Option<&Links>,
        command: Option<&crate::passes::Command>,
    ) -> Self {
        let (elevation_deg, geometric_elevation_deg) = refraction.reported_deg(look.elevation_deg);
        Self {
            time: pass_time(time),
            azimuth_deg: look.azimuth_deg,
            elevation_deg,
            geometric_elevation_deg,
            range_km: look.range_km,
            range_rate_km_s: look.range_rate_km_s,
            doppler: DopplerDto::new(frequency_hz, look.range_rate_km_s),
            links: links.map(|links| links.tunings(look.range_rate_km_s)),
            rotator_azimuth_deg: command.map(|c| c.azimuth_deg),
            rotator_elevation_deg: command.map(|c| c.elevation_deg),
            pointing_error_deg: command.map(|c| c.pointing_error_deg),
        }
    }
}

impl PassDto {
    /// The pass with its tracking table, the Doppler at `frequency_hz` (or
    /// of the `links`) on each sample, its elevations refracted by
    /// `refraction`, and the rotator's commands of `plan`.
    pub fn with_track(
        mut self,
        table: &Track,
        frequency_hz: Option<f64>,
        links: Option<&Links>,
        refraction: Refraction,
        plan: Option<&RotatorPlan>,
    ) -> Self {
        self.max_azimuth_rate_deg_s = Some(table.max_azimuth_rate_deg_s);
        self.rotator = plan.map(RotatorPassDto::from);
        let command = |k: usize| plan.map(|plan| &plan.commands[k]);
        let sample = |(k, s): (usize, &crate::passes::TrackSample)| {
            TrackSampleDto::new(s.time, &s.look, refraction, frequency_hz, links, command(k))
        };
        self.track = Some(table.samples.iter().enumerate().map(sample).collect());
        self
    }
}

/// How a pass can be seen by eye (Heavens-Above's convention): above the
/// mask, lit (the sunlit fraction of the Sun's disc, as the satellite sees it,
/// at least 0.5) and the observer's Sun at or below `max_sun_elevation_deg`.
#[derive(Debug, Serialize, ToSchema)]
pub struct VisibilityDto {
    /// "visible": at least one window; "daylight": the observer's Sun is above
    /// the limit throughout; "eclipsed": the satellite is in shadow throughout
    /// the part of the pass the Sun allows.
    #[serde(rename = "type")]
    pub kind: VisibilityTypeDto,
    /// The observer's Sun elevation (topocentric, geometric, no refraction) at
    /// AOS, TCA and LOS, degrees.
    pub sun_elevation_deg: SunElevationsDto,
    /// The maximal intervals in which the satellite can be seen, in time order.
    pub windows: Vec<VisibleWindowDto>,
    /// The first time inside the pass the sunlit fraction falls through 0.5
    /// (Heavens-Above's "enters shadow", a few seconds before the umbra);
    /// null when none.
    #[schema(format = DateTime)]
    pub shadow_entry: Option<String>,
    /// The first time inside the pass the sunlit fraction rises through 0.5; null when none.
    #[schema(format = DateTime)]
    pub shadow_exit: Option<String>,
}

/// The visibility type of a pass.
#[derive(Debug, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum VisibilityTypeDto {
    /// At least one window.
    Visible,
    /// The observer's Sun too high throughout.
    Daylight,
    /// In shadow throughout the part the Sun allows.
    Eclipsed,
}

/// The observer's Sun elevation at the three times of a pass, degrees.
#[derive(Debug, Serialize, ToSchema)]
pub struct SunElevationsDto {
    /// At AOS.
    pub aos: f64,
    /// At TCA.
    pub tca: f64,
    /// At LOS.
    pub los: f64,
}

/// A maximal interval of a pass in which the satellite can be seen; times
/// RFC 3339 to 0.1 ms, ends found to 0.01 s.
#[derive(Debug, Serialize, ToSchema)]
pub struct VisibleWindowDto {
    /// Its start.
    #[schema(format = DateTime)]
    pub start: String,
    /// The highest point inside it (TCA only when TCA is inside).
    #[schema(format = DateTime)]
    pub highest: String,
    /// Its end.
    #[schema(format = DateTime)]
    pub end: String,
    /// Elevation at the start, degrees.
    pub start_elevation_deg: f64,
    /// Elevation at the highest point, degrees.
    pub highest_elevation_deg: f64,
    /// Elevation at the end, degrees.
    pub end_elevation_deg: f64,
    /// Azimuth at the start, degrees from north through east.
    pub start_azimuth_deg: f64,
    /// Azimuth at the highest point, degrees.
    pub highest_azimuth_deg: f64,
    /// Azimuth at the end, degrees.
    pub end_azimuth_deg: f64,
    /// The least (brightest) visual magnitude inside the window; null without
    /// a `standard_magnitude`.
    pub brightest_magnitude: Option<f64>,
}

impl From<&VisibleWindow> for VisibleWindowDto {
    fn from(w: &VisibleWindow) -> Self {
        Self {
            start: w.start.to_rfc3339_tenth_millis(),
            highest: w.highest.to_rfc3339_tenth_millis(),
            end: w.end.to_rfc3339_tenth_millis(),
            start_elevation_deg: w.start_elevation_deg,
            highest_elevation_deg: w.highest_elevation_deg,
            end_elevation_deg: w.end_elevation_deg,
            start_azimuth_deg: w.start_azimuth_deg,
            highest_azimuth_deg: w.highest_azimuth_deg,
            end_azimuth_deg: w.end_azimuth_deg,
            brightest_magnitude: w.brightest_magnitude,
        }
    }
}

impl From<&Visibility> for VisibilityDto {
    fn from(v: &Visibility) -> Self {
        Self {
            kind: match v.kind {
                VisibilityType::Visible => VisibilityTypeDto::Visible,
                VisibilityType::Daylight => VisibilityTypeDto::Daylight,
                VisibilityType::Eclipsed => VisibilityTypeDto::Eclipsed,
            },
            sun_elevation_deg: SunElevationsDto {
                aos: v.sun_elevation_aos_deg,
                tca: v.sun_elevation_tca_deg,
                los: v.sun_elevation_los_deg,
            },
            windows: v.windows.iter().map(VisibleWindowDto::from).collect(),
            shadow_entry: v.shadow_entry.map(Instant::to_rfc3339_tenth_millis),
            shadow_exit: v.shadow_exit.map(Instant::to_rfc3339_tenth_millis),
        }
    }
}

impl From<&Pass> for PassDto {
    fn from(p: &Pass) -> Self {
        Self {
            station_id: None,
            aos: p.aos.to_rfc3339_tenth_millis(),
            tca: p.tca.to_rfc3339_tenth_millis(),
            los: p.los.to_rfc3339_tenth_millis(),
            max_elevation_deg: p.max_elevation_deg,
            aos_azimuth_deg: p.aos_azimuth_deg,
            tca_azimuth_deg: p.tca_azimuth_deg,
            los_azimuth_deg: p.los_azimuth_deg,
            duration_s: p.los.seconds_since(p.aos),
            aos_at_window_start: p.aos_at_window_start,
            los_at_window_end: p.los_at_window_end,
            visibility: p.visibility.as_ref().map(VisibilityDto::from),
            max_azimuth_rate_deg_s: None,
            track: None,
            rotator: None,
            retune: None,
        }
    }
}

/// A pass schedule in a format other than JSON, saved as `stem`: the passes
/// `records`, then in CSV (a catalog's) the sets that failed; a calendar has
/// no place for them. (The handlers answer `json` themselves, with their own
/// shapes; it never comes here.)
pub fn pass_schedule(
    format: PassesFormat,
    stem: &str,
    columns: PassColumns,
    observer: Option<&Observer>,
    records: impl Iterator<Item = PassRecord> + Send + 'static,
    failures: Vec<CatalogFailure>,
) -> Encoded {
    match format {
        PassesFormat::Ics => {
            // The single observer has no id: its place names it.
            let station = observer.map(|o| format!("{},{}", o.lat_deg, o.lon_deg)).unwrap_or_default();
            Encoded::file(Format::Ics, stem, move |out| ics::passes(out, now(), &station, records))
        }
        PassesFormat::Json | PassesFormat::Csv => {
            Encoded::file(Format::Csv, stem, move |out| csv::passes(out, columns, records, &failures))
        }
    }
}
