//! Service configuration: every flag has a `SATRACK_*` environment variable.

use std::net::SocketAddr;

use clap::{Parser, Subcommand, ValueEnum};

/// Log line format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum LogFormat {
    /// Human-readable lines.
    #[default]
    Text,
    /// One JSON object per line, for log collectors.
    Json,
}

/// The Earth orientation that Earth-fixed answers follow: a request's
/// `earth_orientation`, and the server's default for requests without one.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum, serde::Deserialize, serde::Serialize, utoipa::ToSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum EarthOrientationName {
    /// UT1 − UTC and polar motion from the IERS series: ITRF.
    #[default]
    Iers,
    /// UT1 = UTC and no polar motion: TEME turned by GMST alone (the
    /// pseudo-Earth-fixed frame), the answers of satrack before the series.
    None,
}

/// The body whose shadow decides how a satellite is lit: a request's
/// `earth_shadow`, and the server's default for requests without one.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum, serde::Deserialize, serde::Serialize, utoipa::ToSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum EarthShadowName {
    /// The WGS84 ellipsoid, its limb toward the Sun.
    #[default]
    Ellipsoid,
    /// A sphere of the equatorial radius, 6378.137 km: the answers of
    /// satrack before the ellipsoid.
    Sphere,
}

/// What to do instead of serving.
#[derive(Debug, Clone, PartialEq, Eq, Subcommand)]
pub enum Command {
    /// Ask the server at --admin-bind (or --bind without one) for GET /healthz;
    /// exit 0 when it answers 200 (for container health checks: the image has
    /// no curl).
    Healthcheck,
    /// Follow a track stream (`POST /v1/track/stream`) from a satrack server
    /// and drive Hamlib's `rotctld` and `rigctld` over their TCP protocol:
    /// `P az el` while the satellite is above the threshold (then the park),
    /// `F` and `I` for the first link's downlink and uplink at each retune
    /// command (at each tick without `retune_hz`). Exits 0 when the stream
    /// ends or on SIGINT/SIGTERM; reconnects to a dropped live stream.
    Drive(DriveArgs),
}

/// The arguments of `satrack drive`.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub struct DriveArgs {
    /// The satrack server, http://HOST:PORT.
    #[arg(long, default_value = "http://127.0.0.1:8080")]
    pub server: String,
    /// The stream's request, a JSON file (`POST /v1/track/stream`'s body).
    #[arg(long)]
    pub request: std::path::PathBuf,
    /// rotctld's address, HOST:PORT (Hamlib's default port is 4533).
    #[arg(long)]
    pub rotctld: Option<String>,
    /// rigctld's address, HOST:PORT (Hamlib's default port is 4532).
    #[arg(long)]
    pub rigctld: Option<String>,
}

/// satrack: satellite tracking and pointing over HTTP/JSON.
#[derive(Debug, Clone, Parser)]
#[command(name = "satrack", version, about, long_about = None)]
pub struct Config {
    /// Address and port to listen on.
    #[arg(long, env = "SATRACK_BIND", default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,

    /// Log format.
    #[arg(long, env = "SATRACK_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,

    /// The Earth orientation of requests that do not give `earth_orientation`:
    /// `iers` (ITRF, with the IERS series' UT1 − UTC and polar motion) or
    /// `none` (UT1 = UTC, no polar motion).
    #[arg(long, env = "SATRACK_EARTH_ORIENTATION", value_enum, default_value_t = EarthOrientationName::Iers)]
    pub earth_orientation: EarthOrientationName,

    /// The Earth's shadow in requests that do not give `earth_shadow`:
    /// `ellipsoid` (WGS84) or `sphere` (6378.137 km).
    #[arg(long, env = "SATRACK_EARTH_SHADOW", value_enum, default_value_t = EarthShadowName::Ellipsoid)]
    pub earth_shadow: EarthShadowName,

    /// An IERS `finals2000A.all` (or `finals.all`, `finals2000A.data`) to use
    /// instead of the series compiled in, read at start (the file of
    /// <https://datacenter.iers.org> or <https://maia.usno.navy.mil>). GET /healthz gives
    /// the series' last measured and last predicted days.
    #[arg(long, env = "SATRACK_EOP_FILE")]
    pub eop_file: Option<std::path::PathBuf>,

    /// Largest accepted request body, bytes, after any gzip `Content-Encoding`
    /// is taken off. The default holds the whole active catalog in any
    /// encoding: the 8,109 objects of 2023 are 1.4 MB as TLEs in JSON and
    /// 12.2 MB as OMM XML (7.3 MB as KVN), so up to about 11,000 objects as XML
    /// and twice that as TLE, KVN or CSV; gzip takes a tenth of that over the
    /// wire. At most --body-memory-mib.
    #[arg(long, env = "SATRACK_MAX_BODY_BYTES", default_value_t = Limits::DEFAULT.max_body_bytes,
          value_parser = clap::value_parser!(u64).range(1_024..=1 << 30))]
    pub max_body_bytes: u64,

    /// Most time samples one request may ask for.
    #[arg(long, env = "SATRACK_MAX_SAMPLES", default_value_t = Limits::DEFAULT.max_samples,
          value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub max_samples: u64,

    /// Most element sets in one catalog request.
    #[arg(long, env = "SATRACK_MAX_CATALOG_SETS", default_value_t = Limits::DEFAULT.max_catalog_sets,
          value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub max_catalog_sets: u64,

    /// Longest pass search window, days.
    #[arg(long, env = "SATRACK_MAX_PASS_DAYS", default_value_t = Limits::DEFAULT.max_pass_days,
          value_parser = clap::value_parser!(u64).range(1..=365))]
    pub max_pass_days: u64,

    /// Longest window of a whole-catalog pass search, days.
    #[arg(long, env = "SATRACK_MAX_CATALOG_PASS_DAYS", default_value_t = Limits::DEFAULT.max_catalog_pass_days,
          value_parser = clap::value_parser!(u64).range(1..=14))]
    pub max_catalog_pass_days: u64,

    /// Longest window of a conjunction screening, days.
    #[arg(long, env = "SATRACK_MAX_CONJUNCTION_DAYS", default_value_t = Limits::DEFAULT.max_conjunction_days,
          value_parser = clap::value_parser!(u64).range(1..=30))]
    pub max_conjunction_days: u64,

    /// Most work one conjunction screening (`/v1/conjunctions`) may take, in
    /// propagations, in place of --max-work: its knots are counted before it
    /// starts, and the rest is the budget of its sieve and refinement, which
    /// stop with 422 at its end. The 2023 catalog's 8,109 objects for a day
    /// take about 48 million.
    #[arg(long, env = "SATRACK_MAX_CONJUNCTION_WORK", default_value_t = Limits::DEFAULT.max_conjunction_work,
          value_parser = clap::value_parser!(u64).range(1_000..=100_000_000_000))]
    pub max_conjunction_work: u64,

    /// Most stations one pass search may list in `observers`; each station
    /// adds its own search (and its tracks) to the request's work.
    #[arg(long, env = "SATRACK_MAX_STATIONS", default_value_t = Limits::DEFAULT.max_stations,
          value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub max_stations: u64,

    /// Most work one request may ask for, in propagations (one model evaluation
    /// with its frames): estimated from its samples, pass-search grids and SDP4
    /// resonance-integrator steps before any of it is done; past it the request
    /// is refused with 422. What a propagation costs is in benches/README.md.
    #[arg(long, env = "SATRACK_MAX_WORK", default_value_t = Limits::DEFAULT.max_work,
          value_parser = clap::value_parser!(u64).range(1_000..=100_000_000_000))]
    pub max_work: u64,

    /// Memory the requests in progress may hold together, MiB: each is admitted
    /// with its estimated working memory (503 and Retry-After while the budget is
    /// spent; 422 when one request alone needs more than all of it). Keep it
    /// under the container's memory limit less about 64 MiB for the process.
    #[arg(long, env = "SATRACK_MEMORY_BUDGET_MIB", default_value_t = Limits::DEFAULT.memory_budget_mib,
          value_parser = clap::value_parser!(u64).range(16..=1_048_576))]
    pub memory_budget_mib: u64,

    /// Threads of the pool that whole-catalog requests share (0: one per core).
    /// Other requests never wait for this pool.
    #[arg(long, env = "SATRACK_CATALOG_THREADS", default_value_t = 0,
          value_parser = clap::value_parser!(u64).range(0..=1_024))]
    pub catalog_threads: u64,

    /// Whole-catalog requests served at once (they share the catalog pool); more
    /// are refused with 503 and Retry-After rather than queued.
    #[arg(long, env = "SATRACK_CATALOG_CONCURRENCY", default_value_t = 2,
          value_parser = clap::value_parser!(u64).range(1..=1_024))]
    pub catalog_concurrency: u64,

    /// Largest |t − epoch| a request may propagate to, days.
    #[arg(long, env = "SATRACK_MAX_DAYS_FROM_EPOCH", default_value_t = Limits::DEFAULT.max_days_from_epoch,
          value_parser = clap::value_parser!(u64).range(1..=36_500))]
    pub max_days_from_epoch: u64,

    /// Compute requests served at once; more are refused with 503 and Retry-After.
    #[arg(long, env = "SATRACK_CONCURRENCY_LIMIT", default_value_t = 64,
          value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub concurrency_limit: u64,

    /// Track streams (`/v1/track/stream`) served at once, live or dry run;
    /// more are refused with 503 and Retry-After. A live stream holds its
    /// slot (and its passes' plans) while its client stays, up to a day.
    #[arg(long, env = "SATRACK_MAX_STREAMS", default_value_t = Limits::DEFAULT.max_streams,
          value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub max_streams: u64,

    /// Longest track stream, seconds: the most `duration_s` takes, and where
    /// a stream without one ends at the latest.
    #[arg(long, env = "SATRACK_MAX_STREAM_S", default_value_t = Limits::DEFAULT.max_stream_s,
          value_parser = clap::value_parser!(u64).range(1..=86_400))]
    pub max_stream_s: u64,

    /// Time after which a request is answered with 503, seconds.
    #[arg(long, env = "SATRACK_REQUEST_TIMEOUT_S", default_value_t = Limits::DEFAULT.request_timeout_s,
          value_parser = clap::value_parser!(u64).range(1..=3_600))]
    pub request_timeout_s: u64,

    /// Time a client has to send a request's line and headers, seconds, counted
    /// from the connection's start or from its first byte after a response; past
    /// it the connection gets 408 and is closed (slowloris).
    #[arg(long, env = "SATRACK_HEADER_READ_TIMEOUT_S", default_value_t = 10,
          value_parser = clap::value_parser!(u64).range(1..=600))]
    pub header_read_timeout_s: u64,

    /// Time a request body may take to arrive in full, seconds; past it the
    /// request gets 408.
    #[arg(long, env = "SATRACK_BODY_READ_TIMEOUT_S", default_value_t = 20,
          value_parser = clap::value_parser!(u64).range(1..=3_600))]
    pub body_read_timeout_s: u64,

    /// Memory the bodies of the requests in progress may take, MiB: a body's
    /// memory is reserved as it arrives (once inflated, never at its declared
    /// length), then the request parsed from it is charged as the body's size
    /// while both exist, and held until the request is answered and its work
    /// has stopped; past it the request gets 503 and Retry-After. The default
    /// takes two bodies of the largest size at once as they are parsed, four
    /// once parsed, and any number of small ones; with --memory-budget-mib it
    /// bounds what requests hold (64 + 256 MiB, under the 512 MiB the
    /// Deployment allows, with the process's own).
    #[arg(long, env = "SATRACK_BODY_MEMORY_MIB", default_value_t = 64,
          value_parser = clap::value_parser!(u64).range(1..=1_048_576))]
    pub body_memory_mib: u64,

    /// Least rate a request body must arrive at once it has had a second,
    /// bytes a second as sent (compressed or not): what has arrived t seconds
    /// after the head must be at least this × (t − 1). Slower is cut with 408,
    /// so that a few clients trickling bodies cannot hold the connections and
    /// the body memory. 0 turns it off (--body-read-timeout-s still applies).
    #[arg(long, env = "SATRACK_MIN_BODY_RATE_BYTES_S", default_value_t = Limits::DEFAULT.min_body_rate_bytes_s,
          value_parser = clap::value_parser!(u64).range(0..=1 << 30))]
    pub min_body_rate_bytes_s: u64,

    /// Address and port of the admin listener, which serves GET /healthz and
    /// GET /metrics (and nothing else) outside the public port's connection
    /// limit and timeouts, for probes and scrapes (e.g. 0.0.0.0:8081). None
    /// by default; the public port serves both either way.
    #[arg(long, env = "SATRACK_ADMIN_BIND")]
    pub admin_bind: Option<SocketAddr>,

    /// Time a keep-alive connection may wait for its next request, seconds; then
    /// it is closed. Above the 60 s idle timeout of common load balancers, so
    /// that they close first and never reuse a connection being closed here.
    #[arg(long, env = "SATRACK_IDLE_TIMEOUT_S", default_value_t = 75,
          value_parser = clap::value_parser!(u64).range(1..=3_600))]
    pub idle_timeout_s: u64,

    /// Time a response may make no progress, seconds (a client that stops
    /// reading); then the connection is closed and its memory freed.
    #[arg(long, env = "SATRACK_WRITE_TIMEOUT_S", default_value_t = 20,
          value_parser = clap::value_parser!(u64).range(1..=3_600))]
    pub write_timeout_s: u64,

    /// Open connections served at once; past it a new connection is answered 503
    /// and closed, except for a few kept for GET /healthz so that probes still
    /// answer. Lowered at start to fit the open-file limit.
    #[arg(long, env = "SATRACK_MAX_CONNECTIONS", default_value_t = 1_024,
          value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub max_connections: u64,

    /// On SIGTERM or SIGINT: time in-flight requests have to finish, seconds,
    /// before every connection is closed and the process exits 0. Keep it below
    /// the orchestrator's grace period minus any preStop pause.
    #[arg(long, env = "SATRACK_DRAIN_TIMEOUT_S", default_value_t = 30,
          value_parser = clap::value_parser!(u64).range(0..=3_600))]
    pub drain_timeout_s: u64,

    /// Origins allowed by CORS, comma-separated (`*` for any); none by default.
    #[arg(long, env = "SATRACK_CORS_ORIGINS", value_delimiter = ',')]
    pub cors_origins: Vec<String>,

    /// Instead of serving: `healthcheck`.
    #[command(subcommand)]
    pub command: Option<Command>,
}

impl Default for Config {
    /// The defaults of every flag, ignoring the environment: what clap gives for
    /// an empty command line with the environment variables taken off, so that
    /// each default is written once, in its flag's attribute.
    fn default() -> Self {
        let command = <Self as clap::CommandFactory>::command().mut_args(|arg| arg.env(None::<&str>));
        let matches = command.try_get_matches_from(["satrack"]).expect("every flag has a valid default");
        <Self as clap::FromArgMatches>::from_arg_matches(&matches).expect("the defaults make a configuration")
    }
}

impl Config {
    /// The per-request work limits of this configuration.
    pub fn limits(&self) -> Limits {
        Limits {
            max_body_bytes: self.max_body_bytes,
            max_samples: self.max_samples,
            max_catalog_sets: self.max_catalog_sets,
            max_pass_days: self.max_pass_days,
            max_catalog_pass_days: self.max_catalog_pass_days,
            max_conjunction_days: self.max_conjunction_days,
            max_conjunction_work: self.max_conjunction_work,
            max_stations: self.max_stations,
            max_work: self.max_work,
            memory_budget_mib: self.memory_budget_mib,
            max_days_from_epoch: self.max_days_from_epoch,
            request_timeout_s: self.request_timeout_s,
            min_body_rate_bytes_s: self.min_body_rate_bytes_s,
            max_streams: self.max_streams,
            max_stream_s: self.max_stream_s,
        }
    }
}

/// Bounds on the work of one request, stated in the OpenAPI document.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Limits {
    /// Largest request body, bytes.
    pub max_body_bytes: u64,
    /// Most time samples per request.
    pub max_samples: u64,
    /// Most element sets per catalog request.
    pub max_catalog_sets: u64,
    /// Longest pass search, days.
    pub max_pass_days: u64,
    /// Longest whole-catalog pass search, days.
    pub max_catalog_pass_days: u64,
    /// Longest conjunction screening, days.
    pub max_conjunction_days: u64,
    /// Most work one conjunction screening may ask for, in propagations.
    pub max_conjunction_work: u64,
    /// Most stations in one pass search's `observers`.
    pub max_stations: u64,
    /// Most work per request, in propagations.
    pub max_work: u64,
    /// Memory the requests in progress may hold together, MiB.
    pub memory_budget_mib: u64,
    /// Largest |t − epoch|, days.
    pub max_days_from_epoch: u64,
    /// Time a request may compute before it is stopped and answered 503, seconds.
    pub request_timeout_s: u64,
    /// Least rate of a request body after its first second, bytes a second
    /// as sent (408 below it); 0 for none.
    pub min_body_rate_bytes_s: u64,
    /// Track streams served at once.
    pub max_streams: u64,
    /// Longest track stream, seconds.
    pub max_stream_s: u64,
}

impl Limits {
    /// The defaults (docs/operations.md, "Configuration").
    pub const DEFAULT: Limits = Limits {
        max_body_bytes: 16 * 1024 * 1024,
        max_samples: 100_000,
        max_catalog_sets: 20_000,
        max_pass_days: 14,
        max_catalog_pass_days: 1,
        max_conjunction_days: 7,
        max_stations: 64,
        max_work: 50_000_000,
        max_conjunction_work: 150_000_000,
        memory_budget_mib: 256,
        max_days_from_epoch: 3_650,
        request_timeout_s: 30,
        min_body_rate_bytes_s: 65_536,
        max_streams: 64,
        max_stream_s: 86_400,
    };
}

impl Config {
    /// The Earth orientation series: `--eop-file` read (once; each call after
    /// the first that read it gives the same series), or the one compiled in.
    ///
    /// # Errors
    /// The file cannot be read or is no IERS finals file.
    pub fn eop_series(&self) -> Result<&'static crate::eop::EopSeries, String> {
        static READ: std::sync::Mutex<Vec<(std::path::PathBuf, &'static crate::eop::EopSeries)>> =
            std::sync::Mutex::new(Vec::new());
        let Some(path) = &self.eop_file else { return Ok(crate::eop::built_in()) };
        let mut read = READ.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some((_, series)) = read.iter().find(|(p, _)| p == path) {
            return Ok(series);
        }
        let text = std::fs::read_to_string(path).map_err(|e| format!("--eop-file {}: {e}", path.display()))?;
        // A finals2000A file's nutation columns are dX, dY (IAU 2000); a
        // finals file's are dψ, dε (IAU 1980), which GCRF does not use.
        let nutation_offsets = path.file_name().is_some_and(|name| name.to_string_lossy().contains("2000A"));
        let series = crate::eop::EopSeries::parse_finals(&text, nutation_offsets)
            .map_err(|e| format!("--eop-file {}: {e}", path.display()))?;
        let series: &'static crate::eop::EopSeries = Box::leak(Box::new(series));
        read.push((path.clone(), series));
        Ok(series)
    }

    /// Checks what clap cannot: CORS origins, and a body limit that fits the
    /// body memory.
    ///
    /// # Errors
    /// A message naming the bad value.
    pub fn validate(&self) -> Result<(), String> {
        if self.max_body_bytes.saturating_mul(2) > self.body_memory_mib.saturating_mul(1024 * 1024) {
            return Err(format!(
                "--max-body-bytes {} is more than half of what --body-memory-mib {} MiB holds: a body that large \
                 could never be admitted with the request parsed from it",
                self.max_body_bytes, self.body_memory_mib
            ));
        }
        self.eop_series()?;
        if self.admin_bind.is_some_and(|admin| admin == self.bind) {
            return Err(format!("--admin-bind {} is the address of --bind", self.bind));
        }
        if self.cors_origins.iter().any(|o| o == "*") && self.cors_origins.len() > 1 {
            return Err("--cors-origins: '*' allows every origin and cannot be combined with others".into());
        }
        for origin in self.cors_origins.iter().filter(|o| *o != "*") {
            let valid = (origin.starts_with("http://") || origin.starts_with("https://"))
                && !origin.ends_with('/')
                && axum::http::HeaderValue::from_str(origin).is_ok()
                && origin
                    .parse::<axum::http::Uri>()
                    .is_ok_and(|uri| uri.host().is_some() && uri.path() == "/" && uri.query().is_none());
            if !valid {
                return Err(format!(
                    "--cors-origins: {origin:?} is not an origin like https://maps.example.org or http://localhost:3000"
                ));
            }
        }
        Ok(())
    }
}
