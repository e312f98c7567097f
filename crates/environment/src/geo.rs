//! Georeference of a chart: local metres (x east, y north from the south-west corner) to and
//! from latitude/longitude.

use serde::{Deserialize, Serialize};

/// The georeference of a chart, from its JSON sidecar.
///
/// The shipped charts span about 10 km, over which a linear map between the sidecar's corners
/// (a local equirectangular projection) is exact to well under a metre at the corners and
/// within a few metres elsewhere; that is what is implemented.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GeoReference {
    /// Latitude of the south-west corner, degrees.
    pub south_west_lat: f64,
    /// Longitude of the south-west corner, degrees.
    pub south_west_lon: f64,
    /// Latitude of the north-east corner, degrees.
    pub north_east_lat: f64,
    /// Longitude of the north-east corner, degrees.
    pub north_east_lon: f64,
    /// Width of the chart in metres (east-west).
    pub width_m: f64,
    /// Height of the chart in metres (north-south).
    pub height_m: f64,
}

/// A latitude/longitude pair in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LatLon {
    /// Latitude, degrees (positive north).
    pub lat: f64,
    /// Longitude, degrees (positive east).
    pub lon: f64,
}

impl GeoReference {
    /// Latitude/longitude of the local point `(x, y)` in metres from the south-west corner.
    pub fn to_latlon(&self, x: f64, y: f64) -> LatLon {
        LatLon {
            lat: self.south_west_lat
                + y / self.height_m * (self.north_east_lat - self.south_west_lat),
            lon: self.south_west_lon
                + x / self.width_m * (self.north_east_lon - self.south_west_lon),
        }
    }

    /// Local `(x, y)` in metres of a latitude/longitude.
    pub fn to_local(&self, p: LatLon) -> (f64, f64) {
        (
            (p.lon - self.south_west_lon) / (self.north_east_lon - self.south_west_lon)
                * self.width_m,
            (p.lat - self.south_west_lat) / (self.north_east_lat - self.south_west_lat)
                * self.height_m,
        )
    }

    /// Whether a latitude/longitude lies within the chart's bounds.
    pub fn contains(&self, p: LatLon) -> bool {
        let (lat_lo, lat_hi) = min_max(self.south_west_lat, self.north_east_lat);
        let (lon_lo, lon_hi) = min_max(self.south_west_lon, self.north_east_lon);
        (lat_lo..=lat_hi).contains(&p.lat) && (lon_lo..=lon_hi).contains(&p.lon)
    }

    /// The georeference of a sub-window whose south-west corner is at `(x0, y0)` metres and
    /// which is `width_m` × `height_m` large.
    pub fn window(&self, x0: f64, y0: f64, width_m: f64, height_m: f64) -> GeoReference {
        let sw = self.to_latlon(x0, y0);
        let ne = self.to_latlon(x0 + width_m, y0 + height_m);
        GeoReference {
            south_west_lat: sw.lat,
            south_west_lon: sw.lon,
            north_east_lat: ne.lat,
            north_east_lon: ne.lon,
            width_m,
            height_m,
        }
    }
}

fn min_max(a: f64, b: f64) -> (f64, f64) {
    if a <= b { (a, b) } else { (b, a) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hook() -> GeoReference {
        GeoReference {
            south_west_lat: -20.225422206252244,
            south_west_lon: 148.9297243312091,
            north_east_lat: -20.13559108875314,
            north_east_lon: 149.02543082776089,
            width_m: 10000.0,
            height_m: 10000.0,
        }
    }

    #[test]
    fn corners_and_round_trip() {
        let g = hook();
        let ne = g.to_latlon(10000.0, 10000.0);
        assert!((ne.lat - g.north_east_lat).abs() < 1e-12);
        assert!((ne.lon - g.north_east_lon).abs() < 1e-12);
        let (x, y) = g.to_local(g.to_latlon(1234.5, 8765.4));
        assert!((x - 1234.5).abs() < 1e-6 && (y - 8765.4).abs() < 1e-6);
        assert!(g.contains(g.to_latlon(5000.0, 5000.0)));
        assert!(!g.contains(g.to_latlon(-10.0, 5000.0)));
    }

    #[test]
    fn scale_matches_the_earth() {
        // 10 km of latitude is 0.0898 degrees on a sphere of radius 6378 km.
        let g = hook();
        let dlat = g.to_latlon(0.0, 10000.0).lat - g.south_west_lat;
        let metres = dlat.to_radians() * 6_378_137.0;
        assert!((metres - 10000.0).abs() < 20.0, "{metres}");
    }

    #[test]
    fn window_is_consistent() {
        let g = hook();
        let w = g.window(1000.0, 2000.0, 3500.0, 3500.0);
        let a = w.to_latlon(100.0, 200.0);
        let b = g.to_latlon(1100.0, 2200.0);
        assert!((a.lat - b.lat).abs() < 1e-12 && (a.lon - b.lon).abs() < 1e-12);
    }
}
