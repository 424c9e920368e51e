//! The catalog positions' hand-written GeoJSON against serde_json's of the
//! same features.

use geojson::JsonObject;
use satrack::api::routes::positions::PositionFeature;
use satrack::cancel::Cancel;
use satrack::catalog::{Catalog, CatalogOptions, CatalogPosition, CatalogSighting};
use satrack::elements::parse_catalog;
use satrack::formats::csv::PositionRecord;
use satrack::formats::geojson::{FEATURES_PER_PIECE, LazyFeatureCollection, features_json, write_positions};
use satrack::frames::{Earth, Geodetic, LookAngles, Site};
use satrack::time::Instant;
use serde_json::json;

/// The hand-written collection and serde_json's of the same features,
/// with the same foreign members.
fn both_ways(records: &[PositionRecord<'_>], frequency_hz: Option<f64>) -> (String, String) {
    let places: Vec<_> = records.iter().copied().map(Some).collect();
    with_failures(&places, frequency_hz)
}

/// [`both_ways`] of places some of which, failures, have no feature.
fn with_failures(places: &[Option<PositionRecord<'_>>], frequency_hz: Option<f64>) -> (String, String) {
    let mut foreign = JsonObject::new();
    foreign.insert("time".into(), json!("2023-07-05T12:00:00Z"));
    foreign.insert("count".into(), json!(places.len()));
    foreign.insert("errors".into(), json!([{"index": 7, "line": 22, "error": "decayed \"early\""}]));
    let pieces = features_json(places.len(), |place| places[place], frequency_hz, &Cancel::new());
    let mut written = Vec::new();
    write_positions(&mut written, &pieces, &foreign).unwrap();
    let features = places.iter().flatten().map(|&record| PositionFeature::new(record, frequency_hz));
    let serialized = serde_json::to_string(&LazyFeatureCollection::new(features, foreign)).unwrap();
    (String::from_utf8(written).unwrap(), serialized)
}

/// Every set of the catalog fixture's first thousand, where it is and as
/// Porto Alegre sees it, with and without a frequency.
#[test]
fn the_written_positions_are_what_serde_json_writes_of_the_catalog() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/catalog/active-2023-07-04.txt");
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().take(3_000).collect();
    let entries = parse_catalog(&lines.join("\n"), true);
    let catalog = Catalog::new(&entries, &CatalogOptions::default());
    let time = Instant::parse_rfc3339("2023-07-05T12:00:00Z").unwrap();
    let positions = catalog.positions(time, Earth::Wgs84, Default::default()).unwrap();
    let records: Vec<_> = positions.iter().filter_map(|p| p.as_ref().ok().map(PositionRecord::Position)).collect();
    assert_eq!(records.len(), 1_000);
    let (written, serialized) = both_ways(&records, None);
    assert_eq!(written, serialized);
    let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
    let overhead =
        catalog.overhead(time, Earth::Wgs84, &site, None, satrack::light::shadow::EarthShadow::Ellipsoid).unwrap();
    let records: Vec<_> = overhead.sightings().map(PositionRecord::Sighting).collect();
    assert_eq!(records.len(), 1_000);
    for frequency_hz in [None, Some(437.8e6)] {
        let (written, serialized) = both_ways(&records, frequency_hz);
        assert_eq!(written, serialized, "{frequency_hz:?}");
    }
    assert_eq!(both_ways(&[], None).0, both_ways(&[], None).1);
}

/// Names that need escaping or have none, numbers that are not finite or
/// at the ends of the range, and every illumination state.
#[test]
fn the_written_positions_escape_names_and_write_what_is_not_finite_as_null() {
    let position = |index: usize, name: Option<&str>, subpoint: Geodetic| CatalogPosition {
        index,
        name: name.map(str::to_owned),
        norad_id: u64::MAX - index as u64,
        subpoint,
    };
    let here = Geodetic { lat_deg: -30.0346, lon_deg: -51.2177, alt_km: 1e-7 };
    let nowhere = Geodetic { lat_deg: f64::NAN, lon_deg: f64::INFINITY, alt_km: f64::NEG_INFINITY };
    let positions = [
        position(0, Some("say \"hi\"\\ \u{1}\n\t\u{7f} é 🛰"), here),
        position(1, None, nowhere),
        position(usize::MAX, Some(""), Geodetic { lat_deg: -0.0, lon_deg: f64::MIN_POSITIVE, alt_km: 1e300 }),
    ];
    let look =
        LookAngles { azimuth_deg: 359.999_999_999, elevation_deg: -0.0, range_km: 1e-300, range_rate_km_s: -7.5 };
    let sightings: Vec<_> = positions
        .iter()
        .zip([1.0, 0.5, 0.0])
        .zip([None, Some(-0.5), Some(f64::NAN)])
        .map(|((position, sunlit_fraction), geometric_elevation_deg)| CatalogSighting {
            position: position.clone(),
            look,
            geometric_elevation_deg,
            sunlit_fraction,
        })
        .chain([CatalogSighting {
            position: position(3, Some("LOST"), nowhere),
            look: LookAngles {
                azimuth_deg: f64::NAN,
                elevation_deg: f64::NAN,
                range_km: f64::NAN,
                range_rate_km_s: f64::NAN,
            },
            geometric_elevation_deg: None,
            sunlit_fraction: f64::NAN,
        }])
        .collect();
    let records: Vec<_> = positions.iter().map(PositionRecord::Position).collect();
    let (written, serialized) = both_ways(&records, None);
    assert_eq!(written, serialized);
    let records: Vec<_> = sightings.iter().map(PositionRecord::Sighting).collect();
    for frequency_hz in [None, Some(1e9), Some(f64::MAX)] {
        let (written, serialized) = both_ways(&records, frequency_hz);
        assert_eq!(written, serialized, "{frequency_hz:?}");
    }
    // Failed sets: a whole first piece of them, and some further on.
    let places: Vec<_> = (0..3 * FEATURES_PER_PIECE)
        .map(|place| (place >= FEATURES_PER_PIECE && place % 5 != 0).then(|| records[place % records.len()]))
        .collect();
    let (written, serialized) = with_failures(&places, Some(437.8e6));
    assert_eq!(written, serialized);
    assert!(written.contains(r#""features":[{"type":"Feature""#), "{}", &written[..200]);
    let none = vec![None; 2 * FEATURES_PER_PIECE + 1];
    assert_eq!(with_failures(&none, None).0, with_failures(&none, None).1);
}
