//! The `format` field and the encodings it picks: media types, file names,
//! structure, and the formats an endpoint does not offer.

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

const ISS: &str = "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
const STATION: &str = r#"{"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10}"#;

fn station() -> Value {
    serde_json::from_str(STATION).unwrap()
}

/// A request to each endpoint of the formats table, without its `format`.
fn requests() -> Vec<(&'static str, Value)> {
    vec![
        (
            "/v1/ephemeris",
            json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T00:10:00Z", "step_s": 60}),
        ),
        (
            "/v1/passes",
            json!({"tle": ISS, "observer": station(), "start": "2023-07-05T00:00:00Z", "duration_s": 86400}),
        ),
        (
            "/v1/catalog-passes",
            json!({"tle": ISS, "observer": station(), "start": "2023-07-05T00:00:00Z", "duration_s": 86400}),
        ),
        ("/v1/positions", json!({"tle": ISS, "time": "2023-07-05T00:00:00Z"})),
        ("/v1/ground-track", json!({"tle": ISS, "duration_s": 600})),
        ("/v1/footprint", json!({"tle": ISS})),
    ]
}

fn with(mut body: Value, key: &str, value: Value) -> Value {
    body[key] = value;
    body
}

#[tokio::test]
async fn json_is_the_default_and_can_be_asked_for() {
    for (path, body) in requests() {
        let default = post(path, &body).await;
        let asked = post(path, &with(body, "format", json!("json"))).await;
        assert_eq!(default.status, StatusCode::OK, "{path}");
        assert_eq!(asked.status, StatusCode::OK, "{path}");
        assert_eq!(asked.content_type, default.content_type, "{path}");
        assert_eq!(asked.json(), default.json(), "{path}");
        assert!(default.headers.get("content-disposition").is_none(), "{path}: JSON is not a download");
    }
}

#[tokio::test]
async fn an_unknown_format_is_a_422_at_format_listing_the_endpoints_formats() {
    for (path, body) in requests() {
        for format in [json!("xml"), json!("JSON"), json!(""), json!(1)] {
            let reply = post(path, &with(body.clone(), "format", format.clone())).await;
            let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
            let error = &problem["errors"][0];
            assert_eq!(error["pointer"], "/format", "{path} {format}: {problem}");
            if format.is_string() {
                let message = error["message"].as_str().unwrap();
                assert!(message.contains(&format!("unknown value {format}")), "{path}: {message}");
                assert!(message.contains("json"), "{path}: the formats offered are listed: {message}");
            }
        }
    }
}

/// The records of a CSV answer, header first, read by the `csv` crate.
fn csv_records(reply: &Reply) -> Vec<Vec<String>> {
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.content_type, "text/csv; charset=utf-8; header=present");
    let text = std::str::from_utf8(&reply.body).unwrap();
    assert!(text.ends_with("\r\n"), "the last record ends in CRLF too");
    assert!(!text.replace("\r\n", "").contains('\n'), "every line ends in CRLF");
    let mut reader = csv::ReaderBuilder::new().has_headers(false).from_reader(reply.body.as_slice());
    let records: Vec<Vec<String>> = reader.records().map(|r| r.unwrap().iter().map(str::to_owned).collect()).collect();
    let width = records[0].len();
    assert!(records.iter().all(|r| r.len() == width), "every record has the header's width");
    records
}

fn disposition(reply: &Reply) -> &str {
    reply.headers.get("content-disposition").and_then(|v| v.to_str().ok()).unwrap_or_default()
}

/// The column `name` of `records`, as a map from the header.
fn column<'a>(records: &'a [Vec<String>], name: &str) -> Vec<&'a str> {
    let i = records[0].iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}: {:?}", records[0]));
    records[1..].iter().map(|r| r[i].as_str()).collect()
}

/// Asserts that the CSV field `text` is the JSON number `value`: the
/// shortest text that reads back as itself, as JSON prints numbers, and the
/// same `f64`. serde_json reads numbers to within an ulp unless built with
/// `float_roundtrip`, so the value is compared to an ulp here; the CI check
/// (tests/formats/check.py) compares them exactly.
fn same_number(text: &str, value: &Value, what: &str) {
    let x: f64 = text.parse().unwrap_or_else(|_| panic!("{what}: not a number: {text:?}"));
    assert_eq!(serde_json::to_string(&x).unwrap(), text, "{what}: printed as JSON prints it");
    let json = f(value);
    let ulps = (x.to_bits() as i64 - json.to_bits() as i64).abs();
    assert!(x.signum() == json.signum() && ulps <= 1, "{what}: {text} against {json}");
}

fn ephemeris_request(format: &str) -> Value {
    json!({
        "tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T01:00:00Z", "step_s": 30,
        "observer": station(), "standard_magnitude": -1.8, "frequency_hz": 437.8e6, "format": format,
    })
}

#[tokio::test]
async fn an_ephemeris_in_csv_is_the_json_answer_to_the_last_digit() {
    let json = post("/v1/ephemeris", &ephemeris_request("json")).await.json();
    let reply = post("/v1/ephemeris", &ephemeris_request("csv")).await;
    assert_eq!(disposition(&reply), "attachment; filename=\"ephemeris-25544.csv\"");
    let records = csv_records(&reply);
    let points = json["points"].as_array().unwrap();
    assert_eq!(records.len(), points.len() + 1);
    assert_eq!(
        records[0][..8],
        [
            "time_utc",
            "x_teme_km",
            "y_teme_km",
            "z_teme_km",
            "vx_teme_km_s",
            "vy_teme_km_s",
            "vz_teme_km_s",
            "x_ecef_km"
        ]
    );
    for (name, key, i) in [
        ("x_teme_km", "position_teme_km", 0),
        ("vz_teme_km_s", "velocity_teme_km_s", 2),
        ("y_ecef_km", "position_ecef_km", 1),
        ("vx_ecef_km_s", "velocity_ecef_km_s", 0),
    ] {
        for (text, point) in column(&records, name).iter().zip(points) {
            same_number(text, &point[key][i], name);
        }
    }
    for key in [
        "lat_deg",
        "lon_deg",
        "alt_km",
        "azimuth_deg",
        "elevation_deg",
        "range_km",
        "range_rate_km_s",
        "sunlit_fraction",
        "sun_elevation_deg",
        "phase_angle_deg",
        "doppler_factor",
        "doppler_shift_hz",
        "received_frequency_hz",
        "uplink_frequency_hz",
    ] {
        for (text, point) in column(&records, key).iter().zip(points) {
            same_number(text, &point[key], key);
        }
    }
    let mut umbra = 0;
    for (i, point) in points.iter().enumerate() {
        assert_eq!(column(&records, "time_utc")[i], point["time"]);
        assert_eq!(column(&records, "illumination")[i], point["illumination"]);
        match &point["magnitude"] {
            Value::Null => {
                umbra += 1;
                assert_eq!(column(&records, "magnitude")[i], "", "null is an empty field");
            }
            m => same_number(column(&records, "magnitude")[i], m, "magnitude"),
        }
    }
    assert!(umbra > 0, "the hour has the umbra in it");
}

#[tokio::test]
async fn an_ephemeris_in_csv_has_the_columns_the_request_asks_for() {
    let plain = json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T00:01:00Z", "step_s": 60, "format": "csv"});
    let records = csv_records(&post("/v1/ephemeris", &plain).await);
    assert_eq!(records[0].len(), 18, "{:?}", records[0]);
    assert_eq!(records[0][13..], ["lat_deg", "lon_deg", "alt_km", "illumination", "sunlit_fraction"]);
    let seen = with(plain, "observer", station());
    let records = csv_records(&post("/v1/ephemeris", &seen).await);
    assert_eq!(records[0][16..20], ["azimuth_deg", "elevation_deg", "range_km", "range_rate_km_s"]);
    assert_eq!(records[0][22..], ["sun_elevation_deg", "phase_angle_deg"], "no magnitude or Doppler unasked");
}

#[tokio::test]
async fn passes_in_csv_are_the_json_passes() {
    let body = json!({
        "tle": ISS, "observers": [{"id": "poa", "lat_deg": -30.0346, "lon_deg": -51.2177},
                                  {"id": "paris, \"rive gauche\"", "lat_deg": 48.85, "lon_deg": 2.35}],
        "start": "2023-07-05T00:00:00Z", "duration_s": 172800, "standard_magnitude": -1.8,
    });
    let json = post("/v1/passes", &body).await.json();
    let reply = post("/v1/passes", &with(body, "format", json!("csv"))).await;
    assert_eq!(disposition(&reply), "attachment; filename=\"passes-25544.csv\"");
    let records = csv_records(&reply);
    let passes = json["passes"].as_array().unwrap();
    assert!(passes.len() > 10);
    assert_eq!(records.len(), passes.len() + 1);
    assert_eq!(records[0][..5], ["name", "norad_id", "station_id", "aos_utc", "tca_utc"]);
    assert_eq!(records[0].last().unwrap(), "brightest_magnitude");
    let mut visible = 0;
    for (i, pass) in passes.iter().enumerate() {
        let field = |name: &str| column(&records, name)[i];
        assert_eq!(field("name"), "ISS (ZARYA)");
        assert_eq!(field("norad_id"), "25544");
        assert_eq!(field("station_id"), pass["station_id"], "quoted where it must be, read back as it was");
        for (name, key) in [("aos_utc", "aos"), ("tca_utc", "tca"), ("los_utc", "los")] {
            assert_eq!(field(name), pass[key]);
        }
        for key in ["max_elevation_deg", "aos_azimuth_deg", "tca_azimuth_deg", "los_azimuth_deg", "duration_s"] {
            same_number(field(key), &pass[key], key);
        }
        let v = &pass["visibility"];
        assert_eq!(field("visibility"), v["type"]);
        same_number(field("sun_elevation_tca_deg"), &v["sun_elevation_deg"]["tca"], "sun at TCA");
        let windows = v["windows"].as_array().unwrap();
        assert_eq!(field("visible_windows"), windows.len().to_string());
        if let (Some(first), Some(last)) = (windows.first(), windows.last()) {
            visible += 1;
            assert_eq!(field("visible_start_utc"), first["start"]);
            assert_eq!(field("visible_end_utc"), last["end"]);
            let brightest = windows.iter().map(|w| f(&w["brightest_magnitude"])).fold(f64::INFINITY, f64::min);
            assert_eq!(field("brightest_magnitude").parse::<f64>().unwrap(), brightest);
        } else {
            assert_eq!(field("visible_start_utc"), "");
            assert_eq!(field("brightest_magnitude"), "");
        }
        assert_eq!(field("shadow_entry_utc"), v["shadow_entry"].as_str().unwrap_or_default());
    }
    assert!(visible > 0);
}

#[tokio::test]
async fn a_catalogs_csv_lists_its_failed_sets_as_records_of_their_own() {
    let catalog = format!("{ISS}\nBROKEN\n1 1\n2 2");
    let positions = json!({"tle": catalog, "time": "2023-07-05T00:00:00Z", "strict": false, "observer": station()});
    let json = post("/v1/positions", &positions).await.json();
    let reply = post("/v1/positions", &with(positions, "format", json!("csv"))).await;
    assert_eq!(disposition(&reply), "attachment; filename=\"positions-20230705T000000Z.csv\"");
    let records = csv_records(&reply);
    assert_eq!(records.len(), 3);
    let feature = &json["features"][0];
    assert_eq!(column(&records, "name")[0], "ISS (ZARYA)");
    same_number(column(&records, "lon_deg")[0], &feature["geometry"]["coordinates"][0], "lon");
    same_number(column(&records, "lat_deg")[0], &feature["geometry"]["coordinates"][1], "lat");
    for key in ["alt_km", "azimuth_deg", "elevation_deg", "range_km", "range_rate_km_s", "sunlit_fraction"] {
        same_number(column(&records, key)[0], &feature["properties"][key], key);
    }
    assert_eq!(column(&records, "error")[0], "");
    assert_eq!(records[2][0], "1", "the failed set's index");
    assert_eq!(column(&records, "error_line")[1], json["errors"][0]["line"].to_string());
    assert_eq!(column(&records, "error")[1], json["errors"][0]["reason"]);

    let passes = json!({"tle": format!("{ISS}\nBROKEN\n1 1\n2 2"), "strict": false, "observer": station(), "start": "2023-07-05T00:00:00Z"});
    let json = post("/v1/catalog-passes", &passes).await.json();
    let records = csv_records(&post("/v1/catalog-passes", &with(passes, "format", json!("csv"))).await);
    let n = json["passes"].as_array().unwrap().len();
    assert_eq!(records.len(), 1 + n + 1);
    assert_eq!(records[0][..3], ["index", "name", "norad_id"]);
    assert_eq!(column(&records, "aos_utc")[0], json["passes"][0]["aos"]);
    assert_eq!(column(&records, "error")[n], json["errors"][0]["reason"]);
    assert_eq!(column(&records, "aos_utc")[n], "");
}

#[tokio::test]
async fn each_endpoint_refuses_the_formats_it_does_not_offer() {
    let offered: [(&str, &[&str]); 6] = [
        ("/v1/ephemeris", &["json", "csv", "oem", "kml", "czml"]),
        ("/v1/passes", &["json", "csv", "ics"]),
        ("/v1/catalog-passes", &["json", "csv", "ics"]),
        ("/v1/positions", &["json", "csv", "kml"]),
        ("/v1/ground-track", &["json", "kml", "czml"]),
        ("/v1/footprint", &["json", "kml", "czml"]),
    ];
    for ((path, body), (same, formats)) in requests().into_iter().zip(offered) {
        assert_eq!(path, same);
        for format in ["json", "csv", "oem", "ics", "kml", "czml"] {
            let reply = post(path, &with(body.clone(), "format", json!(format))).await;
            if formats.contains(&format) {
                assert_eq!(reply.status, StatusCode::OK, "{path} {format}: {}", String::from_utf8_lossy(&reply.body));
                assert_eq!(disposition(&reply).is_empty(), format == "json", "{path} {format}");
                continue;
            }
            let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
            assert_eq!(problem["errors"][0]["pointer"], "/format");
            assert_eq!(
                problem["errors"][0]["message"],
                format!("unknown value \"{format}\": this endpoint offers the formats {}", formats.join(", ")),
            );
        }
    }
}

#[tokio::test]
async fn tracking_tables_come_in_json_only() {
    let body = json!({"tle": ISS, "observer": station(), "start": "2023-07-05T00:00:00Z", "track_step_s": 10});
    for format in ["csv", "ics"] {
        let reply = post("/v1/passes", &with(body.clone(), "format", json!(format))).await;
        let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], "/format", "{problem}");
    }
}

#[tokio::test]
async fn an_oem_is_ccsds_kvn_of_the_teme_states_in_time_order() {
    let times = ["2023-07-05T00:02:00Z", "2023-07-05T00:00:00.5Z", "2023-07-05T00:02:00Z", "2023-07-05T00:01:00Z"];
    let body = json!({"tle": ISS, "times": times});
    let json = post("/v1/ephemeris", &body).await.json();
    let reply = post("/v1/ephemeris", &with(body, "format", json!("oem"))).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.content_type, "text/plain; charset=us-ascii");
    assert_eq!(disposition(&reply), "attachment; filename=\"ephemeris-25544.oem\"");
    let text = std::str::from_utf8(&reply.body).unwrap();
    assert!(text.is_ascii());
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "CCSDS_OEM_VERS = 2.0");
    let value = |key: &str| {
        let prefix = format!("{key} = ");
        lines.iter().find_map(|l| l.strip_prefix(&prefix)).unwrap_or_else(|| panic!("no {key}: {text}"))
    };
    assert!(value("CREATION_DATE").len() >= 19);
    assert_eq!(value("ORIGINATOR"), "SATRACK");
    assert_eq!(value("OBJECT_NAME"), "ISS (ZARYA)");
    assert_eq!(value("OBJECT_ID"), "1998-067A");
    assert_eq!(value("CENTER_NAME"), "EARTH");
    assert_eq!(value("REF_FRAME"), "TEME");
    assert_eq!(value("TIME_SYSTEM"), "UTC");
    assert_eq!(value("START_TIME"), "2023-07-05T00:00:00.500");
    assert_eq!(value("STOP_TIME"), "2023-07-05T00:02:00.000");
    let meta = lines.iter().position(|l| *l == "META_START").unwrap();
    let stop = lines.iter().position(|l| *l == "META_STOP").unwrap();
    assert!(meta < stop);
    let data: Vec<&str> = lines[stop + 1..].iter().copied().filter(|l| !l.is_empty()).collect();
    assert_eq!(data.len(), 3, "sorted, each time once: {data:?}");
    let points = json["points"].as_array().unwrap();
    // The JSON's points in the order of the request: 1 is 00:00:00.5, 3 is 00:01, 0 is 00:02.
    for (line, k) in data.iter().zip([1, 3, 0]) {
        let fields: Vec<&str> = line.split(' ').collect();
        assert_eq!(fields.len(), 7, "{line}");
        assert_eq!(format!("{}Z", fields[0]), points[k]["time"]);
        for i in 0..3 {
            same_number(fields[1 + i], &points[k]["position_teme_km"][i], "position");
            same_number(fields[4 + i], &points[k]["velocity_teme_km_s"][i], "velocity");
        }
    }
}

/// The content lines of an iCalendar text, unfolded, after checking its
/// physical lines: CRLF, at most 75 octets.
fn unfolded(text: &str) -> Vec<String> {
    assert!(text.ends_with("\r\n"));
    let mut lines: Vec<String> = Vec::new();
    for physical in text.strip_suffix("\r\n").unwrap().split("\r\n") {
        assert!(!physical.contains('\n') && !physical.contains('\r'), "a bare line break: {physical:?}");
        assert!(physical.len() <= 75, "{} octets: {physical}", physical.len());
        match physical.strip_prefix(' ') {
            Some(rest) => lines.last_mut().unwrap().push_str(rest),
            None => lines.push(physical.to_owned()),
        }
    }
    lines
}

#[tokio::test]
async fn a_calendar_has_one_event_per_pass_with_a_uid_that_stays() {
    let body = json!({
        "tle": ISS, "observers": [{"id": "poa", "lat_deg": -30.0346, "lon_deg": -51.2177},
                                  {"id": "paris; rive gauche", "lat_deg": 48.85, "lon_deg": 2.35}],
        "start": "2023-07-05T00:00:00Z", "duration_s": 172800, "standard_magnitude": -1.8,
    });
    let json = post("/v1/passes", &body).await.json();
    let reply = post("/v1/passes", &with(body.clone(), "format", json!("ics"))).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.content_type, "text/calendar; charset=utf-8");
    assert_eq!(disposition(&reply), "attachment; filename=\"passes-25544.ics\"");
    let lines = unfolded(std::str::from_utf8(&reply.body).unwrap());
    assert_eq!(lines[..2], ["BEGIN:VCALENDAR", "VERSION:2.0"]);
    assert!(lines.iter().any(|l| l.starts_with("PRODID:")));
    assert_eq!(lines.last().unwrap(), "END:VCALENDAR");
    let passes = json["passes"].as_array().unwrap();
    let events: Vec<&[String]> = lines.split(|l| l == "BEGIN:VEVENT").skip(1).collect();
    assert_eq!(events.len(), passes.len());
    let mut uids = std::collections::HashSet::new();
    for (event, pass) in events.iter().zip(passes) {
        let value = |name: &str| {
            let prefix = format!("{name}:");
            event.iter().find_map(|l| l.strip_prefix(&prefix)).unwrap_or_else(|| panic!("no {name}: {event:?}"))
        };
        let basic = |t: &Value| {
            let t = satrack::time::Instant::parse_rfc3339(t.as_str().unwrap()).unwrap();
            t.to_datetime().format("%Y%m%dT%H%M%SZ").to_string()
        };
        assert_eq!(value("DTSTART"), basic(&pass["aos"]), "AOS to the second, rounded down");
        let los = satrack::time::Instant::parse_rfc3339(pass["los"].as_str().unwrap()).unwrap();
        let end = satrack::time::Instant::parse_rfc3339(&format!(
            "{}-{}-{}T{}:{}:{}Z",
            &value("DTEND")[..4],
            &value("DTEND")[4..6],
            &value("DTEND")[6..8],
            &value("DTEND")[9..11],
            &value("DTEND")[11..13],
            &value("DTEND")[13..15]
        ))
        .unwrap();
        let after = end.seconds_since(los);
        assert!((0.0..1.0).contains(&after), "DTEND is LOS rounded up: {after} s after");
        assert!(value("DTSTAMP").ends_with('Z'));
        assert!(uids.insert(value("UID").to_owned()), "UIDs are unique");
        assert!(value("UID").starts_with("25544-"));
        let summary = value("SUMMARY");
        assert_eq!(summary, format!("ISS (ZARYA) pass\\, max {:.1}°", f(&pass["max_elevation_deg"])));
        let description = value("DESCRIPTION");
        let station = pass["station_id"].as_str().unwrap().replace(';', "\\;");
        assert!(description.contains(&format!("over {station}\\n")), "{description}");
        for key in ["aos_azimuth_deg", "tca_azimuth_deg", "los_azimuth_deg"] {
            assert!(description.contains(&format!("azimuth {:.1}°", f(&pass[key]))), "{key}: {description}");
        }
        let kind = pass["visibility"]["type"].as_str().unwrap();
        assert!(description.contains(&format!("Visibility: {kind}")), "{description}");
        if kind == "visible" {
            assert!(description.contains("Visible from "), "{description}");
            assert!(description.contains("magnitude "), "{description}");
        }
    }
    // The same schedule again: the same UIDs, so a calendar updates its events.
    let again = post("/v1/passes", &with(body, "format", json!("ics"))).await;
    let uids_again: std::collections::HashSet<String> = unfolded(std::str::from_utf8(&again.body).unwrap())
        .into_iter()
        .filter_map(|l| l.strip_prefix("UID:").map(str::to_owned))
        .collect();
    assert_eq!(uids_again, uids);
}

#[tokio::test]
async fn a_catalogs_calendar_names_each_satellite() {
    let meridian = "MERIDIAN 7\n1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n\
                    2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";
    let body = json!({"tle": format!("{ISS}\n{meridian}"), "observer": station(), "start": "2023-07-05T00:00:00Z", "format": "ics"});
    let reply = post("/v1/catalog-passes", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(disposition(&reply), "attachment; filename=\"catalog-passes-20230705T000000Z.ics\"");
    let lines = unfolded(std::str::from_utf8(&reply.body).unwrap());
    let summaries: Vec<&String> = lines.iter().filter(|l| l.starts_with("SUMMARY:")).collect();
    assert!(summaries.iter().any(|l| l.starts_with("SUMMARY:ISS (ZARYA) pass")));
    assert!(summaries.iter().any(|l| l.starts_with("SUMMARY:MERIDIAN 7 pass")));
}

/// The biggest ephemeris the defaults allow, and one sample more.
pub(crate) fn largest_ephemeris(format: &str, extra: u64) -> Value {
    json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-06T03:46:39Z", "step_s": 1.0 - extra as f64 * 1e-5,
           "observer": station(), "format": format})
}

#[tokio::test]
async fn every_format_is_admitted_and_refused_as_json_is() {
    let app = |config: satrack::config::Config| satrack::api::app(&config);
    // The defaults, a memory budget too small for 100,000 samples, and too little work.
    let configs = [
        satrack::config::Config::default(),
        satrack::config::Config { memory_budget_mib: 12, ..satrack::config::Config::default() },
        satrack::config::Config { max_work: 50_000, ..satrack::config::Config::default() },
    ];
    for (k, config) in configs.into_iter().enumerate() {
        for extra in [0, 1] {
            let mut answers = Vec::new();
            for format in ["json", "csv", "oem"] {
                let body = largest_ephemeris(format, extra).to_string();
                let request = axum::http::Request::post("/v1/ephemeris")
                    .header("content-type", "application/json")
                    .body(axum::body::Body::from(body))
                    .unwrap();
                let response = tower::ServiceExt::oneshot(app(config.clone()), request).await.unwrap();
                let status = response.status();
                // An admitted answer's head is enough: dropping its body stops the rest.
                let detail = if status == StatusCode::OK {
                    assert!(response.headers().get("content-length").is_none(), "{format}: streamed");
                    String::new()
                } else {
                    let body = http_body_util::BodyExt::collect(response.into_body()).await.unwrap().to_bytes();
                    serde_json::from_slice::<Value>(&body).unwrap()["detail"].to_string()
                };
                answers.push((status, detail));
            }
            let admitted = k == 0 && extra == 0;
            assert_eq!(answers[0].0, if admitted { StatusCode::OK } else { StatusCode::UNPROCESSABLE_ENTITY });
            assert!(answers.iter().all(|a| *a == answers[0]), "{answers:?}");
        }
    }
}

/// The head and the body's length of a raw HTTP/1.1 POST over a socket.
pub(crate) fn post_over_socket(port: u16, path: &str, body: &str) -> (String, usize) {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream.set_read_timeout(Some(std::time::Duration::from_secs(120))).unwrap();
    write!(
        stream,
        "POST {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).unwrap();
    let end = response.windows(4).position(|w| w == b"\r\n\r\n").map_or(response.len(), |i| i + 4);
    (String::from_utf8_lossy(&response[..end]).to_lowercase(), response.len() - end)
}

#[test]
fn the_largest_text_answers_stream_in_bounded_memory() {
    // Sixteen of the largest ephemerides at once, half CSV and half OEM: some
    // 450 MB of text in all, were the documents built before they are sent.
    largest_answers_stream_in_bounded_memory(&["csv", "oem"], 16, 10_000_000, 8);
}

/// `clients` of the largest ephemerides at once over sockets to the real
/// binary, in turn in each of `formats`: each one answered (at least
/// `min_served` of them; the rest refused as busy) is streamed chunked as a
/// download of more than `min_bytes`, and the server's peak memory stays
/// under 160 MiB.
pub(crate) fn largest_answers_stream_in_bounded_memory(
    formats: &[&str],
    clients: usize,
    min_bytes: usize,
    min_served: usize,
) {
    // It loads both cores for seconds: not while a test measures CPU time.
    let _serial = crate::cost::serial();
    let server = crate::process::Server::start_quiet(&[]);
    let port = server.port;
    let format = |i: usize| formats[i % formats.len()];
    let clients: Vec<_> = (0..clients)
        .map(|i| {
            let body = largest_ephemeris(format(i), 0).to_string();
            std::thread::spawn(move || post_over_socket(port, "/v1/ephemeris", &body))
        })
        .collect();
    let mut served = 0;
    for (i, client) in clients.into_iter().enumerate() {
        let (head, length) = client.join().unwrap();
        if head.starts_with("http/1.1 503") {
            continue;
        }
        assert!(head.starts_with("http/1.1 200"), "{head}");
        assert!(head.contains("transfer-encoding: chunked"), "streamed, not sized up front: {head}");
        let extension = format(i);
        assert!(head.contains(&format!("content-disposition: attachment; filename=\"ephemeris-25544.{extension}\"")));
        assert!(length > min_bytes, "{extension}: {length} bytes");
        served += 1;
    }
    assert!(served >= min_served, "{served} served");
    let peak_mib = crate::cost::peak_rss_mib(&server);
    assert!(peak_mib < 160.0, "peak RSS {peak_mib:.0} MiB");
}

#[tokio::test]
async fn the_openapi_document_lists_each_endpoints_formats_and_media_types() {
    let doc = get("/openapi.json").await.json();
    const KML: &str = "application/vnd.google-earth.kml+xml";
    const CZML: &str = "application/vnd.cesium.czml+json";
    let cases: [(&str, &[&str], &[&str]); 6] = [
        (
            "/v1/ephemeris",
            &["json", "csv", "oem", "kml", "czml"],
            &["application/json", "text/csv", "text/plain", KML, CZML],
        ),
        ("/v1/passes", &["json", "csv", "ics"], &["application/json", "text/csv", "text/calendar"]),
        ("/v1/catalog-passes", &["json", "csv", "ics"], &["application/json", "text/csv", "text/calendar"]),
        ("/v1/positions", &["json", "csv", "kml"], &["application/geo+json", "text/csv", KML]),
        ("/v1/ground-track", &["json", "kml", "czml"], &["application/geo+json", CZML, KML]),
        ("/v1/footprint", &["json", "kml", "czml"], &["application/geo+json", CZML, KML]),
    ];
    for (path, formats, media) in cases {
        let operation = &doc["paths"][path]["post"];
        let request = operation["requestBody"]["content"]["application/json"]["schema"]["$ref"].as_str().unwrap();
        let request = &doc["components"]["schemas"][request.rsplit('/').next().unwrap()];
        let format = request["properties"]["format"]["$ref"].as_str().unwrap();
        let format = &doc["components"]["schemas"][format.rsplit('/').next().unwrap()];
        assert_eq!(format["enum"], json!(formats), "{path}");
        let content = operation["responses"]["200"]["content"].as_object().unwrap();
        let mut keys: Vec<&str> = content.keys().map(String::as_str).collect();
        let mut media = media.to_vec();
        keys.sort_unstable();
        media.sort_unstable();
        assert_eq!(keys, media, "{path}");
        for (key, value) in content {
            if !key.contains("json") {
                assert!(value["example"].as_str().is_some_and(|e| e.len() > 100), "{path} {key} has an example");
            }
        }
    }
}

#[tokio::test]
async fn the_documented_examples_have_the_headers_the_answers_have() {
    use satrack::api::http::examples::{EPHEMERIS_CSV_EXAMPLE, PASSES_CSV_EXAMPLE, POSITIONS_CSV_EXAMPLE};
    let first_line = |text: &str| text.split("\r\n").next().unwrap().to_owned();
    let ephemeris = json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T00:01:00Z", "step_s": 60,
                           "observer": station(), "format": "csv"});
    let passes = json!({"tle": ISS, "observer": station(), "start": "2023-07-05T00:00:00Z", "format": "csv"});
    let positions = json!({"tle": ISS, "time": "2023-07-05T00:00:00Z", "format": "csv"});
    for (path, body, example) in [
        ("/v1/ephemeris", ephemeris, EPHEMERIS_CSV_EXAMPLE),
        ("/v1/passes", passes, PASSES_CSV_EXAMPLE),
        ("/v1/positions", positions, POSITIONS_CSV_EXAMPLE),
    ] {
        let reply = post(path, &body).await;
        assert_eq!(first_line(std::str::from_utf8(&reply.body).unwrap()), first_line(example), "{path}");
    }
}

#[test]
fn file_names_are_safe_in_a_quoted_header_parameter() {
    assert_eq!(
        satrack::api::runtime::encoding::filename("ephemeris-25544", satrack::api::runtime::encoding::Format::Csv),
        "ephemeris-25544.csv"
    );
    assert_eq!(
        satrack::api::runtime::encoding::filename("passes \"x\"/..\\y", satrack::api::runtime::encoding::Format::Ics),
        "passes__x__.._y.ics"
    );
}
