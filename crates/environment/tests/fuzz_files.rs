//! Fuzzing of the chart and current files the program reads (issue #9's fuzzing item, beside
//! `fuzz_formats.rs` for the network files):
//! - chart images: arbitrary bytes, and mutations of a small valid PNG chart (a crop of the Hook
//!   Passage chart) — flipped bytes, truncations, overwritten runs, and its header rewritten to
//!   claim another size with a valid checksum (the way a decompression bomb would);
//! - chart sidecars: arbitrary text, and the shipped sidecar with values replaced by odd ones;
//! - CF-NetCDF currents: mutations of the classic and NetCDF-4 fixtures (flipped bytes,
//!   truncations, overwritten runs), read over the Hook Passage chart.
//!
//! Nothing may panic; every rejection is an error with a message; every accepted chart
//! classifies into a map with water or is refused with a message; every accepted current
//! answers finite velocities or "no data".
//!
//! The case count is `FUZZ_CASES` (default 256, what CI runs); the documented full run is
//! `FUZZ_CASES=10000 cargo test --release -p armsp-environment --test fuzz_files`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::sync::OnceLock;

use armsp_environment::Vec3;
use armsp_environment::builtin;
use armsp_environment::geo::LatLon;
use armsp_environment::map::chart::{Chart, ClassifyConfig, classify};
use armsp_environment::map::{CellClass, TerrainMap};
use proptest::prelude::*;

mod common;
use common::{data, hook};

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

/// A 96 × 96 crop of the Hook Passage chart with land, the uncertain band and water, as PNG.
fn small_chart_png() -> &'static [u8] {
    static PNG: OnceLock<Vec<u8>> = OnceLock::new();
    PNG.get_or_init(|| {
        let chart = builtin::chart("hook-passage-10km").unwrap();
        let (x0, y0, side) = (430, 380, 96);
        let pixels: Vec<u8> = (0..side)
            .flat_map(|r| (0..side).map(move |c| (c, r)))
            .flat_map(|(c, r)| chart.pixel(x0 + c, y0 + r))
            .collect();
        let mut png = Vec::new();
        let enc = image::codecs::png::PngEncoder::new(&mut png);
        image::ImageEncoder::write_image(
            enc,
            &pixels,
            side as u32,
            side as u32,
            image::ExtendedColorType::Rgb8,
        )
        .unwrap();
        png
    })
}

fn water_fraction(map: &TerrainMap) -> f64 {
    map.count(CellClass::Water) as f64 / (map.nx() * map.ny()) as f64
}

/// The crop's classification must still see land and water, or the seed proves nothing.
#[test]
fn the_seed_chart_classifies() {
    let chart = Chart::from_bytes("crop.png", small_chart_png(), None).unwrap();
    let c = classify(&chart, &ClassifyConfig::default(), Some(10.0)).unwrap();
    let water = water_fraction(&c.map);
    assert!(water > 0.1 && water < 0.9, "water fraction {water}");
}

/// The small sidecar is accepted as it is, or its mutations prove nothing.
#[test]
fn the_seed_sidecar_is_accepted() {
    let chart = Chart::from_bytes("crop.png", small_chart_png(), Some(&small_sidecar())).unwrap();
    assert_eq!(chart.metres_per_pixel(), Some(10.0));
}

/// CRC-32 of PNG chunks (ISO 3309), so that a rewritten header still passes the decoder's
/// checksum and reaches its size checks.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// `png` with its IHDR chunk claiming `width × height` (checksum recomputed).
fn with_size(png: &[u8], width: u32, height: u32) -> Vec<u8> {
    let mut out = png.to_vec();
    // Signature (8), IHDR length (4), "IHDR" (4), width, height, ...; CRC over type + data.
    out[16..20].copy_from_slice(&width.to_be_bytes());
    out[20..24].copy_from_slice(&height.to_be_bytes());
    let crc = crc32(&out[12..29]);
    out[29..33].copy_from_slice(&crc.to_be_bytes());
    out
}

/// `png` with every chunk's checksum recomputed (as far as its chunk structure holds), so that
/// a mutation of a chunk's data reaches the decoder instead of its checksum test.
fn with_crcs(mut png: Vec<u8>) -> Vec<u8> {
    let mut at = 8;
    while at + 12 <= png.len() {
        let len = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
        let Some(end) = (at + 8).checked_add(len).filter(|e| e + 4 <= png.len()) else {
            break;
        };
        let crc = crc32(&png[at + 4..end]);
        png[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        at = end + 4;
    }
    png
}

/// A byte-level mutation of a file.
#[derive(Debug, Clone)]
enum Mutation {
    /// XOR one byte (at a fraction of the length) with a mask.
    Flip(f64, u8),
    /// Keep only a fraction of the file.
    Truncate(f64),
    /// Overwrite a run of bytes from a fraction of the length.
    Overwrite(f64, Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (0.0f64..1.0, 1u8..=255).prop_map(|(at, m)| Mutation::Flip(at, m)),
        1 => (0.0f64..1.0).prop_map(Mutation::Truncate),
        2 => (0.0f64..1.0, proptest::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(at, run)| Mutation::Overwrite(at, run)),
    ]
}

fn mutate(bytes: &[u8], ms: &[Mutation]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    for m in ms {
        if out.is_empty() {
            break;
        }
        let at = |f: f64| ((f * out.len() as f64) as usize).min(out.len() - 1);
        match m {
            Mutation::Flip(f, mask) => {
                let i = at(*f);
                out[i] ^= mask;
            }
            Mutation::Truncate(f) => {
                let keep = at(*f);
                out.truncate(keep);
            }
            Mutation::Overwrite(f, run) => {
                let i = at(*f);
                for (k, b) in run.iter().enumerate() {
                    if let Some(slot) = out.get_mut(i + k) {
                        *slot = *b;
                    }
                }
            }
        }
    }
    out
}

/// Decodes `bytes` as a chart (with `sidecar`) and classifies what is accepted: no panic, an
/// error with a message, or a map with water.
fn read_chart(bytes: &[u8], sidecar: Option<&str>) {
    match Chart::from_bytes("fuzz.png", bytes, sidecar) {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(chart) => classify_accepted(&chart),
    }
}

/// Classifies an accepted chart: a map with water, or an error with a message.
fn classify_accepted(chart: &Chart) {
    assert!(chart.width > 0 && chart.height > 0);
    assert_eq!(chart.pixels.len(), chart.width * chart.height);
    match classify(chart, &ClassifyConfig::default(), Some(10.0)) {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(c) => assert!(water_fraction(&c.map) > 0.0),
    }
}

const SIDECAR: &str = include_str!("../charts/hook-passage-10km.json");

/// The shipped sidecar's fields for the 96 × 96 crop (960 m at its 10 m a pixel).
fn small_sidecar() -> String {
    SIDECAR
        .lines()
        .map(|line| match line.split_once(':') {
            Some((key, _)) if key.contains("width_m") || key.contains("height_m") => {
                format!("{key}: 960,")
            }
            Some((key, _)) if key.contains("\"pixels\"") => format!("{key}: 96,"),
            _ => line.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `sidecar` with the values of its numeric fields `k` replaced by the `value`s.
fn sidecar_with(sidecar: &str, changes: &[(usize, String)]) -> String {
    let mut fields = 0;
    sidecar
        .lines()
        .map(|line| {
            let numeric = line
                .split_once(':')
                .is_some_and(|(_, v)| v.trim().trim_end_matches(',').parse::<f64>().is_ok());
            let mut out = line.to_string();
            if numeric {
                if let Some((_, value)) = changes.iter().rev().find(|(k, _)| *k == fields) {
                    let (key, v) = line.split_once(':').unwrap();
                    let comma = if v.trim_end().ends_with(',') { "," } else { "" };
                    out = format!("{key}: {value}{comma}");
                }
                fields += 1;
            }
            out
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A JSON value that breaks georeferences in interesting ways.
fn odd_json_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("1e-308".to_string()),
        Just("null".to_string()),
        Just("\"10\"".to_string()),
        Just("[]".to_string()),
        Just("{}".to_string()),
        Just("99999999999999999999999".to_string()),
        Just("181".to_string()),
        Just("-91".to_string()),
        any::<f64>()
            .prop_filter("JSON numbers are finite", |v| v.is_finite())
            .prop_map(|v| format!("{v:e}")),
        (-200.0f64..200.0).prop_map(|v| v.to_string()),
    ]
}

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(data(name)).unwrap()
}

/// A scratch file for one case (NetCDF files are read from a path).
fn scratch(bytes: &[u8]) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!("armsp-fuzz-nc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}.nc", N.fetch_add(1, Ordering::Relaxed)));
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Reads `bytes` as a NetCDF current over the Hook Passage chart: no panic, an error with a
/// message, or a field whose every answer is finite or "no data".
fn read_netcdf(bytes: &[u8]) {
    #[cfg(feature = "netcdf")]
    {
        use armsp_environment::current::netcdf::{NetcdfRequest, load};
        let path = scratch(bytes);
        let map = hook();
        let got = load(
            &path,
            map,
            &NetcdfRequest::new("2026-03-01T00:00:00Z", 100.0),
        );
        std::fs::remove_file(&path).unwrap();
        match got {
            Err(e) => assert!(!e.to_string().is_empty()),
            Ok(field) => {
                for (fx, fy, z, t) in [
                    (0.5, 0.5, 0.0, 0.0),
                    (0.2, 0.7, 30.0, 1800.0),
                    (0.9, 0.1, 80.0, 7200.0),
                ] {
                    let p = Vec3::new(fx * map.width_m(), fy * map.height_m(), z);
                    if let Some(v) = field.velocity_at(&p, t) {
                        assert!(v.iter().all(|c| c.is_finite()), "{v:?} at {p:?}");
                    }
                }
                assert!(field.peak_speed().is_finite());
            }
        }
    }
    #[cfg(not(feature = "netcdf"))]
    let _ = (bytes, scratch, hook);
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_bytes_as_a_chart(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        read_chart(&bytes, None);
        // The same bytes after a PNG signature, so that they reach the PNG decoder.
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        png.extend_from_slice(&bytes);
        read_chart(&png, None);
    }

    #[test]
    fn mutated_charts(ms in proptest::collection::vec(mutation(), 1..6)) {
        let bytes = mutate(small_chart_png(), &ms);
        read_chart(&bytes, None);
        // The same with valid checksums: the mutation reaches the header fields, the filters
        // and the compressed stream.
        read_chart(&with_crcs(bytes), None);
    }

    #[test]
    fn charts_claiming_another_size(
        width in prop_oneof![Just(0u32), 1u32..300, Just(10_001), Just(65_535), Just(u32::MAX)],
        height in prop_oneof![Just(0u32), 1u32..300, Just(10_001), Just(65_535), Just(u32::MAX)],
        ms in proptest::collection::vec(mutation(), 0..3),
    ) {
        let png = with_size(small_chart_png(), width, height);
        read_chart(&png, None);
        read_chart(&mutate(&png, &ms), None);
    }

    #[test]
    fn arbitrary_sidecars(text in "[ -~\n]{0,300}") {
        read_chart(small_chart_png(), Some(&text));
    }

    #[test]
    fn mutated_sidecars(changes in proptest::collection::vec((0usize..10, odd_json_value()), 1..4)) {
        let text = sidecar_with(&small_sidecar(), &changes);
        match Chart::from_bytes("crop.png", small_chart_png(), Some(&text)) {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(chart) => {
                let s = chart.sidecar.as_ref().unwrap();
                let g = s.georef();
                prop_assert!(g.width_m > 0.0 && g.height_m > 0.0);
                // An accepted georeference maps its corners into the chart's metres and back.
                let (x, y) = g.to_local(LatLon { lat: s.north_east_lat, lon: s.north_east_lon });
                prop_assert!(x.is_finite() && y.is_finite(), "{x} {y} from {s:?}");
                let back = g.to_latlon(0.5 * g.width_m, 0.5 * g.height_m);
                prop_assert!(back.lat.is_finite() && back.lon.is_finite(), "{back:?} from {s:?}");
                classify_accepted(&chart);
            }
        }
    }

    #[test]
    fn mutated_netcdf_currents(
        which in 0usize..3,
        ms in proptest::collection::vec(mutation(), 1..5),
    ) {
        static FILES: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
        let files = FILES.get_or_init(|| {
            ["odd-layout.nc", "hycom-analytic.nc", "hycom-partial.nc"]
                .iter()
                .map(|n| fixture(n))
                .collect()
        });
        read_netcdf(&mutate(&files[which], &ms));
    }
}
