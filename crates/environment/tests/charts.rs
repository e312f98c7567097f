//! The shipped charts must classify right: cells labelled coast match the chart's true land.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use armsp_environment::builtin;
use armsp_environment::map::CellClass;
use armsp_environment::map::chart::{Chart, ClassifyConfig, classify};

/// Land colour of the shipped charts, from their sidecars ("land tan (165,135,90)", quantised
/// to steps of 12 in the image).
const LAND: [f64; 3] = [165.0, 135.0, 90.0];

fn is_true_land(p: [u8; 3]) -> bool {
    let d2: f64 = (0..3).map(|i| (f64::from(p[i]) - LAND[i]).powi(2)).sum();
    d2 < 20.0 * 20.0
}

fn agreement(chart: &Chart) -> (f64, f64) {
    let c = classify(chart, &ClassifyConfig::default(), None).unwrap();
    let (w, h) = (chart.width, chart.height);
    let mut agree = 0usize;
    let mut land = 0usize;
    for row in 0..h {
        for col in 0..w {
            let truth = is_true_land(chart.pixel(col, row));
            land += usize::from(truth);
            let coast = CellClass::of(c.map.cell_value(col, h - 1 - row)) == CellClass::Coast;
            agree += usize::from(truth == coast);
        }
    }
    (agree as f64 / (w * h) as f64, land as f64 / (w * h) as f64)
}

#[test]
fn hook_and_whitsunday_passage_coast_matches_true_land() {
    for name in ["hook-passage-10km", "whitsunday-passage-10km"] {
        let chart = builtin::chart(name).unwrap();
        let (agree, land) = agreement(&chart);
        assert!(agree >= 0.995, "{name}: {agree}");
        let recorded = chart.sidecar.as_ref().unwrap().land_fraction.unwrap();
        assert!(
            (land - recorded).abs() < 0.002,
            "{name}: truth mask {land} vs sidecar {recorded}"
        );
    }
}

#[test]
fn overview_chart_classifies_and_keeps_the_uncertain_band() {
    let chart = builtin::chart("whitsundays-40km").unwrap();
    let (agree, _) = agreement(&chart);
    assert!(agree >= 0.995, "{agree}");
    let c = classify(&chart, &ClassifyConfig::default(), None).unwrap();
    let unc = c.map.count(CellClass::Uncertain) as f64 / (2000.0 * 2000.0);
    let recorded = chart.sidecar.as_ref().unwrap().uncertain_fraction.unwrap();
    assert!((unc - recorded).abs() < 0.005, "{unc} vs {recorded}");
    assert_eq!(c.map.cell_m(), 20.0);
    for v in c.map.values() {
        assert!(
            *v == 0.0 || *v == 1.0 || (*v > 0.0 && *v <= 0.35),
            "value {v} outside the allowed set"
        );
    }
}

#[test]
fn georeference_comes_from_the_sidecar() {
    let chart = builtin::chart("hook-passage-10km").unwrap();
    let map = classify(&chart, &ClassifyConfig::default(), None)
        .unwrap()
        .map;
    let g = map.georef().unwrap();
    let sw = g.to_latlon(0.0, 0.0);
    assert!((sw.lat + 20.225422206252244).abs() < 1e-12);
    let crop = map.crop(100, 200, 350, 350).unwrap();
    let a = crop.georef().unwrap().to_latlon(0.0, 0.0);
    let b = g.to_latlon(1000.0, 2000.0);
    assert!((a.lat - b.lat).abs() < 1e-12 && (a.lon - b.lon).abs() < 1e-12);
}

#[test]
fn a_chart_without_water_is_an_error() {
    let mut png = Vec::new();
    {
        let enc = image::codecs::png::PngEncoder::new(&mut png);
        let pixels: Vec<u8> = std::iter::repeat_n([168u8, 132, 96], 64 * 64)
            .flatten()
            .collect();
        image::ImageEncoder::write_image(enc, &pixels, 64, 64, image::ExtendedColorType::Rgb8)
            .unwrap();
    }
    let chart = Chart::from_bytes("land.png", &png, None).unwrap();
    let e = classify(&chart, &ClassifyConfig::default(), Some(10.0)).unwrap_err();
    assert!(e.to_string().contains("no usable water"), "{e}");
    let e = classify(&chart, &ClassifyConfig::default(), None).unwrap_err();
    assert!(e.to_string().contains("map.cell_m"), "{e}");
}

#[test]
fn missing_and_mismatched_sidecars() {
    let e = Chart::open(std::path::Path::new("/definitely/not/here.png")).unwrap_err();
    assert!(e.to_string().contains("/definitely/not/here.png"), "{e}");
    let bytes = include_bytes!("../charts/hook-passage-10km.png");
    let wrong = include_str!("../charts/whitsundays-40km.json");
    let e = Chart::from_bytes("x.png", bytes, Some(wrong)).unwrap_err();
    assert!(e.to_string().contains("sidecar"), "{e}");
    let e = Chart::from_bytes("x.png", bytes, Some("{\"width_m\": 1}")).unwrap_err();
    assert!(e.to_string().contains("missing field"), "{e}");
    // Longitudes a full turn and more apart (seen while writing the sidecar fuzzing: nothing
    // bounded them, the georeference's span was infinite and every local point mapped to NaN).
    let right = include_str!("../charts/hook-passage-10km.json");
    let wide = right
        .replace(
            "\"south_west_lon\": 148.9297243312091",
            "\"south_west_lon\": -1e308",
        )
        .replace(
            "\"north_east_lon\": 149.02543082776089",
            "\"north_east_lon\": 1e308",
        );
    assert_ne!(wide, right);
    let e = Chart::from_bytes("x.png", bytes, Some(&wide)).unwrap_err();
    assert!(e.to_string().contains("longitudes"), "{e}");
}

#[test]
fn generated_networks_have_a_second_way_round_every_bridge_the_chart_allows() {
    // Without the augmentation most k-nearest-neighbour networks on the Hook Passage chart hang
    // some waypoint (sometimes the destination) on a single edge; with it, a bridge is left only
    // where no other pair across it has a line of sight over water.
    use armsp_environment::network::{NetworkConfig, generate};
    let map = hook_passage();
    let plain = NetworkConfig {
        two_edge_connected: false,
        two_connected: false,
        ..NetworkConfig::default()
    };
    let cfg = NetworkConfig::default();
    let mask = map.coast_mask(cfg.edge_clearance_m);
    let (mut before, mut after) = (0, 0);
    for seed in 1..=20u64 {
        before += usize::from(!generate(&plain, &map, seed).unwrap().bridges().is_empty());
        let net = generate(&cfg, &map, seed).unwrap();
        let bridges = net.bridges();
        after += usize::from(!bridges.is_empty());
        for k in bridges {
            // The two sides of the bridge, by a search over the other edges.
            let e = net.edge(k);
            let mut side = vec![false; net.node_count()];
            let mut stack = vec![e.a];
            side[e.a] = true;
            while let Some(x) = stack.pop() {
                for &(y, kk) in net.neighbours(x) {
                    if kk != k && !side[y] {
                        side[y] = true;
                        stack.push(y);
                    }
                }
            }
            for a in (0..net.node_count()).filter(|&a| side[a]) {
                for b in (0..net.node_count()).filter(|&b| !side[b]) {
                    let (p, q) = (net.node(a).position, net.node(b).position);
                    assert!(
                        (a, b) == (e.a, e.b)
                            || (b, a) == (e.a, e.b)
                            || !mask.segment_clear((p.x, p.y), (q.x, q.y)),
                        "seed {seed}: bridge {} – {} has a way round by {} – {}",
                        net.node(e.a).id,
                        net.node(e.b).id,
                        net.node(a).id,
                        net.node(b).id
                    );
                }
            }
        }
    }
    assert!(before >= 10, "{before} of 20 plain networks had a bridge");
    assert!(
        after * 4 <= before,
        "{after} of 20 kept one, against {before}"
    );
}

#[test]
fn generated_networks_have_a_second_way_round_every_cut_waypoint_the_chart_allows() {
    // A waypoint whose loss splits the network (the only gateway to the destination's part of
    // the chart) is given a way round where any pair across it has a line of sight over water.
    use armsp_environment::network::{NetworkConfig, generate};
    let map = hook_passage();
    let cfg = NetworkConfig::default();
    let edge_only = NetworkConfig {
        two_connected: false,
        ..NetworkConfig::default()
    };
    let mask = map.coast_mask(cfg.edge_clearance_m);
    // The parts left when waypoint `v` is removed: a label per node (`usize::MAX` for `v`).
    let parts = |net: &armsp_environment::network::Network, v: usize| {
        let n = net.node_count();
        let mut label = vec![usize::MAX; n];
        for s in (0..n).filter(|&s| s != v) {
            if label[s] != usize::MAX {
                continue;
            }
            label[s] = s;
            let mut stack = vec![s];
            while let Some(x) = stack.pop() {
                for &(y, _) in net.neighbours(x) {
                    if y != v && label[y] == usize::MAX {
                        label[y] = s;
                        stack.push(y);
                    }
                }
            }
        }
        label
    };
    let cut_count = |net: &armsp_environment::network::Network| {
        (0..net.node_count())
            .filter(|&v| {
                let l = parts(net, v);
                let mut seen = l.iter().filter(|&&x| x != usize::MAX);
                let first = seen.next().copied();
                seen.any(|&x| Some(x) != first)
            })
            .count()
    };
    let (mut before, mut after) = (0, 0);
    for seed in 1..=20u64 {
        before += cut_count(&generate(&edge_only, &map, seed).unwrap());
        let net = generate(&cfg, &map, seed).unwrap();
        after += cut_count(&net);
        for v in 0..net.node_count() {
            let l = parts(&net, v);
            for a in (0..net.node_count()).filter(|&a| a != v) {
                for b in (0..net.node_count()).filter(|&b| b != v && l[b] != l[a]) {
                    let (p, q) = (net.node(a).position, net.node(b).position);
                    assert!(
                        !mask.segment_clear((p.x, p.y), (q.x, q.y)),
                        "seed {seed}: cut waypoint {} has a way round by {} – {}",
                        net.node(v).id,
                        net.node(a).id,
                        net.node(b).id
                    );
                }
            }
        }
    }
    assert!(
        before >= 20,
        "{before} cut waypoints in 20 networks without the augmentation"
    );
    assert!(
        after * 4 <= before,
        "{after} cut waypoints kept, against {before}"
    );
}

/// The Hook Passage chart classified at its own resolution.
fn hook_passage() -> armsp_environment::map::TerrainMap {
    let chart = builtin::chart("hook-passage-10km").unwrap();
    armsp_environment::map::chart::classify(&chart, &Default::default(), chart.metres_per_pixel())
        .unwrap()
        .map
}
