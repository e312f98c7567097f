//! CF-NetCDF currents read back against the analytic fields their files were written from
//! (`scripts/make_current_fixtures.py`), and the errors a file that does not fit gets.
#![cfg(feature = "netcdf")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::sync::Arc;

use armsp_environment::Vec3;
use armsp_environment::current::netcdf::{NetcdfRequest, load};
use armsp_environment::current::{
    CurrentConfig, CurrentGrid, CurrentModel, CurrentSampler, CurrentSource, NetcdfConfig, NoData,
};
use armsp_environment::map::TerrainMap;

mod common;
use common::{data, hook};

fn request(depth_max_m: f64) -> NetcdfRequest<'static> {
    NetcdfRequest::new("2026-03-01T00:00:00Z", depth_max_m)
}

/// The analytic field a fixture was written from, from its global attributes.
struct Analytic {
    u: Vec<f64>,
    v: Vec<f64>,
    origin: Vec<f64>,
}

impl Analytic {
    fn of(path: &Path) -> Analytic {
        let f = netcdf_reader::NcFile::open(path).unwrap();
        let get = |n: &str| f.global_attribute(n).unwrap().value.as_f64_vec().unwrap();
        let start = f
            .global_attribute("analytic_start")
            .unwrap()
            .value
            .as_string()
            .unwrap();
        assert_eq!(start, "2026-03-01T00:00:00Z");
        Analytic {
            u: get("analytic_u"),
            v: get("analytic_v"),
            origin: get("analytic_origin"),
        }
    }

    fn at(&self, lon: f64, lat: f64, depth: f64, hours: f64) -> [f64; 2] {
        let (dl, dp) = (lon - self.origin[0], lat - self.origin[1]);
        let q =
            |c: &[f64]| c[0] + c[1] * dl + c[2] * dp + c[3] * depth + c[4] * hours + c[5] * dl * dp;
        [q(&self.u), q(&self.v)]
    }
}

/// Largest difference between the field read and the analytic one over scattered points of
/// the chart, depths `[z_lo, 100]` m and the first four hours.
fn worst_error(file: &str, z_lo: f64) -> f64 {
    let map = hook();
    let path = data(file);
    let field = load(&path, map, &request(100.0)).unwrap();
    field
        .check_covers(map, 100.0, Some((0.0, 4.0 * 3600.0)))
        .unwrap();
    let a = Analytic::of(&path);
    let geo = map.georef().unwrap();
    let mut worst = 0.0f64;
    for k in 0..4000 {
        let s = k as f64 * 0.618_033_988_749_895;
        let (x, y) = (
            map.width_m() * s.fract(),
            map.height_m() * (s * 1.37).fract(),
        );
        let z = z_lo + (100.0 - z_lo) * (s * 2.71).fract();
        let t = 4.0 * 3600.0 * (s * 3.33).fract();
        let got = field.velocity_at(&Vec3::new(x, y, z), t).unwrap();
        let ll = geo.to_latlon(x, y);
        let want = a.at(ll.lon, ll.lat, z, t / 3600.0);
        worst = worst
            .max((got.x - want[0]).abs())
            .max((got.y - want[1]).abs());
        assert_eq!(got.z, 0.0, "no vertical velocity in the file");
    }
    worst
}

#[test]
fn cmems_layout_reads_back_to_float_precision() {
    // NetCDF-4, deflate, float32 with NaN fill: only the f32 storage of the values remains.
    let e = worst_error("cmems-analytic.nc", 0.494025);
    eprintln!("CMEMS layout: worst read-back error {e:.2e} m/s");
    assert!(e < 2e-6, "{e}");
}

#[test]
fn hycom_layout_reads_back_to_its_packing() {
    // short × 0.001 m/s: half a packing step.
    let e = worst_error("hycom-analytic.nc", 0.0);
    eprintln!("HYCOM layout: worst read-back error {e:.2e} m/s");
    assert!(e <= 0.0005 + 1e-6, "{e}");
}

#[test]
fn axes_are_found_by_attributes_in_any_order() {
    // (time, lat, lon, z), latitude descending, longitudes below −180°, heights positive up,
    // cm/s packed with an offset, time in minutes since a date with a zone.
    let e = worst_error("odd-layout.nc", 0.0);
    eprintln!("unusual layout: worst read-back error {e:.2e} m/s");
    assert!(e <= 0.5 * 0.01 * 0.01 + 1e-6, "{e}");
}

#[test]
fn files_that_do_not_fit_are_refused_by_name() {
    let map = hook();
    #[track_caller]
    fn msg<T>(r: armsp_environment::Result<T>) -> String {
        r.err().expect("an error").to_string()
    }
    let e = msg(load(&data("hycom-partial.nc"), map, &request(100.0))
        .and_then(|f| f.check_covers(map, 100.0, None)));
    assert!(
        e.contains("does not cover the chart") && e.contains("east edge"),
        "{e}"
    );
    let e = msg(load(&data("cmems-land.nc"), map, &request(100.0))
        .and_then(|f| f.check_covers(map, 100.0, None)));
    assert!(
        e.contains("no data") && e.contains("water cells") && e.contains("lat -20."),
        "{e}"
    );
    let e = msg(load(&data("hycom-analytic.nc"), map, &request(200.0))
        .and_then(|f| f.check_covers(map, 200.0, None)));
    assert!(e.contains("down to 125 m") && e.contains("200"), "{e}");
    let e = msg(load(&data("hycom-analytic.nc"), map, &request(100.0))
        .and_then(|f| f.check_covers(map, 100.0, Some((0.0, 18_000.0)))));
    assert!(e.contains("+4.00 h") && e.contains("+5.00 h"), "{e}");
    let mut bad_start = request(100.0);
    bad_start.start_time = "2026-02-30T00:00:00Z";
    let e = msg(load(&data("hycom-analytic.nc"), map, &bad_start));
    assert!(e.contains("start_time") && e.contains("2026-02-30"), "{e}");
    let mut bad_var = request(100.0);
    bad_var.u = Some("uu");
    let e = msg(load(&data("cmems-analytic.nc"), map, &bad_var));
    assert!(e.contains("`uu`") && e.contains("uo"), "{e}");
    // A chart without a georeference cannot place a longitude.
    let plain = TerrainMap::from_values(10, 10, 100.0, vec![1.0; 100]).unwrap();
    let e = msg(load(&data("cmems-analytic.nc"), &plain, &request(100.0)));
    assert!(e.contains("no georeference"), "{e}");
}

#[test]
fn nearest_fill_extends_the_field_to_the_coast() {
    let map = hook();
    let mut req = request(100.0);
    req.no_data = NoData::Nearest;
    let f = load(&data("cmems-land.nc"), map, &req).unwrap();
    assert_eq!(f.no_data_nodes(), 0);
    f.check_covers(map, 100.0, None).unwrap();
    // Nodes away from the hole keep the file's values.
    let g = load(&data("cmems-analytic.nc"), map, &request(100.0)).unwrap();
    let p = Vec3::new(500.0, 500.0, 10.0);
    assert_eq!(f.velocity_at(&p, 0.0), g.velocity_at(&p, 0.0));
}

fn netcdf_config(perturbation_mps: f64, update_rate: f64) -> CurrentConfig {
    CurrentConfig {
        source: CurrentSource::Netcdf,
        update_rate,
        netcdf: NetcdfConfig {
            file: data("cmems-analytic.nc").display().to_string(),
            start_time: "2026-03-01T00:00:00Z".to_string(),
            perturbation_mps,
            ..NetcdfConfig::default()
        },
        ..CurrentConfig::default()
    }
}

#[test]
fn the_vehicle_senses_the_forecast_and_flies_the_perturbed_truth() {
    let map = hook();
    let model = CurrentModel::build(&netcdf_config(0.1, 0.3), map, 7, None).unwrap();
    let forecast = Arc::clone(model.forecast().unwrap());
    let mut largest = 0.0f64;
    for k in 0..200 {
        let s = k as f64 * 0.618_033_988_749_895;
        let p = Vec3::new(
            map.width_m() * s.fract(),
            map.height_m() * (s * 1.37).fract(),
            1.0 + 90.0 * (s * 2.1).fract(),
        );
        let t = 7000.0 * (s * 3.3).fract();
        let sensed = model.snapshot(t);
        // The sensed field is the forecast, frozen at the update's start.
        let want = forecast.velocity_at(&p, sensed.valid_from_s).unwrap();
        assert!((sensed.velocity(&p) - want).norm() < 1e-12);
        // The grid the planner builds on it answers the same.
        let grid = CurrentGrid::lazy(Arc::new(sensed), [0.0, 0.0, 10_000.0, 10_000.0], 20.0);
        assert!((grid.velocity(&p) - want).norm() < 1e-12);
        // The truth departs from it by the vortices, up to about the perturbation's peak.
        let dev = (model.truth(t).velocity(&p) - want).xy().norm();
        largest = largest.max(dev);
        assert!(dev <= 0.1 * 1.5, "{dev}");
    }
    assert!(
        largest > 0.01,
        "the truth differs from the forecast: {largest}"
    );
    // Without a perturbation the truth is the forecast.
    let exact = CurrentModel::build(&netcdf_config(0.0, 0.3), map, 7, None).unwrap();
    let p = Vec3::new(4000.0, 6000.0, 20.0);
    assert!(
        (exact.truth(1234.0).velocity(&p) - exact.snapshot(1234.0).velocity(&p)).norm() < 1e-12
    );
}

#[test]
fn a_forecast_that_changes_advances_the_updates_even_with_a_frozen_walk() {
    let map = hook();
    let model = CurrentModel::build(&netcdf_config(0.1, 0.0), map, 7, None).unwrap();
    assert!(!model.is_frozen());
    assert_eq!(model.step_at(3599.0), 59);
    let p = Vec3::new(5000.0, 5000.0, 10.0);
    let (a, b) = (model.snapshot(0.0), model.snapshot(3600.0));
    // The analytic field's time coefficients make an hour's change measurable.
    assert!((a.velocity(&p) - b.velocity(&p)).norm() > 0.01);
    // The vortex part, frozen, is the same at both times.
    let (ta, tb) = (model.truth(0.0), model.truth(3600.0));
    assert!(
        ((ta.velocity(&p) - a.velocity(&p)) - (tb.velocity(&p) - b.velocity(&p))).norm() < 1e-9
    );
}

#[test]
fn configuration_errors_name_the_key() {
    let mut c = netcdf_config(0.1, 0.3);
    c.netcdf.start_time = "soon".to_string();
    let e = c.validate("current").unwrap_err().to_string();
    assert!(
        e.contains("current.netcdf.start_time") && e.contains("soon"),
        "{e}"
    );
    let mut c = netcdf_config(0.1, 0.3);
    c.netcdf.file = String::new();
    let e = c.validate("current").unwrap_err().to_string();
    assert!(e.contains("current.netcdf.file"), "{e}");
    let mut c = CurrentConfig::default();
    c.netcdf.file = "forecast.nc".to_string();
    let e = c.validate("current").unwrap_err().to_string();
    assert!(
        e.contains("current.netcdf.file") && e.contains("lamb"),
        "{e}"
    );
    let e = CurrentModel::build(
        &CurrentConfig {
            netcdf: NetcdfConfig {
                file: "/nonexistent/forecast.nc".to_string(),
                ..netcdf_config(0.1, 0.3).netcdf
            },
            ..netcdf_config(0.1, 0.3)
        },
        hook(),
        1,
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("/nonexistent/forecast.nc"), "{e}");
}
