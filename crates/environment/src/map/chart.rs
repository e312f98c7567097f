//! Chart images and their classification into coast / uncertain / water by k-means on
//! colour (thesis §4.2.1).
//!
//! **Labelling decision.** A chart has several shades of water, a land colour and often a
//! grey shallow band, so the colours are clustered into [`ClassifyConfig::clusters`] groups
//! (default 12, more than the number of shades one expects) and every cluster is labelled from
//! its centroid colour `(r, g, b)`:
//! - **coast** if it is dark (`max(r, g, b) < 50`: ink, coastline strokes);
//! - **water** if blue dominates (`b ≥ r`, `b ≥ g` and `b − r ≥ 40`);
//! - **uncertain** if it is unsaturated (`max − min ≤ 40`: grey or white shallows); its value is
//!   `0.35 · clamp((b − r + 64) / 128, 0.1, 1)`, so bluer greys count as safer;
//! - **coast** otherwise (tan, brown, green or yellow land).
//!
//! Colours are clustered through their histogram (weights = pixel counts), which gives the same
//! centroids as clustering every pixel and makes a 1000 × 1000 chart cost milliseconds.

use std::collections::HashMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::kmeans::{kmeans, nearest};
use super::{CellClass, TerrainMap, UNCERTAIN_MAX};
use crate::error::{ConfigError, EnvError, Result};
use crate::geo::GeoReference;
use crate::seeding::stream;

/// The JSON sidecar of a chart: georeference and scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChartSidecar {
    /// Attribution and provenance.
    #[serde(default)]
    pub source: Option<String>,
    /// Latitude of the south-west corner.
    pub south_west_lat: f64,
    /// Longitude of the south-west corner.
    pub south_west_lon: f64,
    /// Latitude of the north-east corner.
    pub north_east_lat: f64,
    /// Longitude of the north-east corner.
    pub north_east_lon: f64,
    /// East-west extent in metres.
    pub width_m: f64,
    /// North-south extent in metres.
    pub height_m: f64,
    /// Metres per pixel.
    pub metres_per_pixel: f64,
    /// Description of the colours used.
    #[serde(default)]
    pub colours: Option<String>,
    /// Fraction of land pixels, when the chart's maker recorded it.
    #[serde(default)]
    pub land_fraction: Option<f64>,
    /// Fraction of uncertain (shallow) pixels, when recorded.
    #[serde(default)]
    pub uncertain_fraction: Option<f64>,
}

impl ChartSidecar {
    /// The georeference this sidecar describes.
    pub fn georef(&self) -> GeoReference {
        GeoReference {
            south_west_lat: self.south_west_lat,
            south_west_lon: self.south_west_lon,
            north_east_lat: self.north_east_lat,
            north_east_lon: self.north_east_lon,
            width_m: self.width_m,
            height_m: self.height_m,
        }
    }
}

/// A decoded chart image, row-major from the top (north) row, with its sidecar if it has one.
#[derive(Debug, Clone)]
pub struct Chart {
    /// File name (or built-in name) of the chart.
    pub name: String,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// RGB pixels, `row * width + col`, row 0 at the top (north).
    pub pixels: Vec<[u8; 3]>,
    /// Georeference and scale, if the chart came with a sidecar.
    pub sidecar: Option<ChartSidecar>,
}

/// The longest side of a chart, pixels (the largest shipped chart is 2000 × 2000; at this size an
/// RGBA image still decodes within the image decoder's default 512 MiB allocation limit).
pub const MAX_CHART_SIDE: usize = 10_000;

impl Chart {
    /// Opens a PNG or JPEG chart; a sidecar `<same stem>.json` next to it is read if present.
    pub fn open(path: &Path) -> Result<Chart> {
        let bytes = std::fs::read(path).map_err(|source| EnvError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let sidecar_path = path.with_extension("json");
        let sidecar = match std::fs::read_to_string(&sidecar_path) {
            Ok(s) => Some(s),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(source) => {
                return Err(EnvError::Io {
                    path: sidecar_path,
                    source,
                });
            }
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string());
        Chart::from_bytes(&name, &bytes, sidecar.as_deref())
    }

    /// Decodes a chart from encoded image bytes and optional sidecar JSON text. A chart may be
    /// at most [`MAX_CHART_SIDE`] pixels on a side: the size is read from the header first, so
    /// that a file claiming a huge image is refused before anything is allocated for it.
    pub fn from_bytes(name: &str, bytes: &[u8], sidecar_json: Option<&str>) -> Result<Chart> {
        let image_err = |message: String| EnvError::Image {
            path: name.to_string(),
            message,
        };
        // One parse of the header: its size is checked before the decoder allocates anything.
        let decoder = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| image_err(e.to_string()))?
            .into_decoder()
            .map_err(|e| image_err(e.to_string()))?;
        let (w, h) = image::ImageDecoder::dimensions(&decoder);
        if w as usize > MAX_CHART_SIDE || h as usize > MAX_CHART_SIDE {
            return Err(image_err(format!(
                "the image is {w} × {h} pixels; a chart may be at most {MAX_CHART_SIDE} × \
                 {MAX_CHART_SIDE}"
            )));
        }
        let img =
            image::DynamicImage::from_decoder(decoder).map_err(|e| image_err(e.to_string()))?;
        let rgb = img.to_rgb8();
        let (width, height) = (rgb.width() as usize, rgb.height() as usize);
        if width == 0 || height == 0 {
            return Err(EnvError::Image {
                path: name.into(),
                message: "image is empty".into(),
            });
        }
        let pixels = rgb.pixels().map(|p| p.0).collect();
        let sidecar = match sidecar_json {
            Some(text) => {
                let s: ChartSidecar =
                    serde_json::from_str(text).map_err(|e| EnvError::Sidecar {
                        path: name.to_string(),
                        message: e.to_string(),
                    })?;
                validate_sidecar(name, &s, width, height)?;
                Some(s)
            }
            None => None,
        };
        Ok(Chart {
            name: name.to_string(),
            width,
            height,
            pixels,
            sidecar,
        })
    }

    /// Metres per pixel from the sidecar.
    pub fn metres_per_pixel(&self) -> Option<f64> {
        self.sidecar.as_ref().map(|s| s.metres_per_pixel)
    }

    /// The pixel at column `col`, row `row` from the top.
    pub fn pixel(&self, col: usize, row: usize) -> [u8; 3] {
        self.pixels[row * self.width + col]
    }
}

fn validate_sidecar(name: &str, s: &ChartSidecar, width: usize, height: usize) -> Result<()> {
    let bad = |message: String| EnvError::Sidecar {
        path: name.to_string(),
        message,
    };
    let finite = [
        s.south_west_lat,
        s.south_west_lon,
        s.north_east_lat,
        s.north_east_lon,
        s.width_m,
        s.height_m,
        s.metres_per_pixel,
    ];
    if finite.iter().any(|v| !v.is_finite()) {
        return Err(bad("non-finite georeference value".into()));
    }
    if s.metres_per_pixel <= 0.0 || s.width_m <= 0.0 || s.height_m <= 0.0 {
        return Err(bad(
            "metres_per_pixel, width_m and height_m must be positive".into(),
        ));
    }
    if !(-90.0..=90.0).contains(&s.south_west_lat) || !(-90.0..=90.0).contains(&s.north_east_lat) {
        return Err(bad("latitude outside [-90, 90]".into()));
    }
    // Longitudes east or west of Greenwich (−180…180) or from it eastwards (0…360).
    if !(-180.0..=360.0).contains(&s.south_west_lon)
        || !(-180.0..=360.0).contains(&s.north_east_lon)
        || s.north_east_lon - s.south_west_lon > 360.0
    {
        return Err(bad(format!(
            "longitudes {} and {} outside [-180, 360] or more than 360° apart",
            s.south_west_lon, s.north_east_lon
        )));
    }
    if s.north_east_lat <= s.south_west_lat || s.north_east_lon <= s.south_west_lon {
        return Err(bad(
            "north-east corner is not north-east of the south-west corner".into(),
        ));
    }
    let expect_w = width as f64 * s.metres_per_pixel;
    let expect_h = height as f64 * s.metres_per_pixel;
    if (expect_w - s.width_m).abs() > 0.01 * s.width_m
        || (expect_h - s.height_m).abs() > 0.01 * s.height_m
    {
        return Err(bad(format!(
            "image is {width} × {height} px at {} m/px = {expect_w} × {expect_h} m, but the sidecar says {} × {} m",
            s.metres_per_pixel, s.width_m, s.height_m
        )));
    }
    Ok(())
}

/// Settings of the k-means chart classification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClassifyConfig {
    /// Number of colour clusters (3..=64).
    pub clusters: usize,
    /// Maximum Lloyd iterations (1..=1000).
    pub max_iterations: usize,
}

impl Default for ClassifyConfig {
    fn default() -> Self {
        Self {
            clusters: 12,
            max_iterations: 100,
        }
    }
}

impl ClassifyConfig {
    /// Checks every value; `prefix` is the dotted key of this table.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        crate::check::count_in_range(&format!("{prefix}.clusters"), self.clusters, 3, 64)?;
        crate::check::count_in_range(
            &format!("{prefix}.max_iterations"),
            self.max_iterations,
            1,
            1000,
        )
    }
}

/// One colour cluster and the label it received.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClusterLabel {
    /// Centroid colour, 0–255 per channel.
    pub centroid: [f64; 3],
    /// Label from the centroid (see the module docs).
    pub class: String,
    /// Cell value given to the cluster's pixels.
    pub value: f32,
    /// Fraction of the chart's pixels in the cluster.
    pub fraction: f64,
}

/// A classified chart: the terrain map and how each colour cluster was labelled.
#[derive(Debug, Clone)]
pub struct Classification {
    /// The terrain map (row 0 south), one cell per pixel.
    pub map: TerrainMap,
    /// The clusters, largest first.
    pub clusters: Vec<ClusterLabel>,
}

/// Value of a cluster with centroid `c` (0–255 per channel), by the rule in the module docs.
pub fn label_colour(c: [f64; 3]) -> f32 {
    let (r, g, b) = (c[0], c[1], c[2]);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    if max < 50.0 {
        0.0
    } else if b >= r && b >= g && b - r >= 40.0 {
        1.0
    } else if max - min <= 40.0 {
        (f64::from(UNCERTAIN_MAX) * ((b - r + 64.0) / 128.0).clamp(0.1, 1.0)) as f32
    } else {
        0.0
    }
}

/// Classifies a chart into a terrain map by k-means on pixel colour (thesis §4.2.1).
///
/// `cell_m` overrides the sidecar's metres per pixel; one of the two must be given. Errors if
/// the chart has no water at all.
pub fn classify(
    chart: &Chart,
    config: &ClassifyConfig,
    cell_m: Option<f64>,
) -> Result<Classification> {
    config.validate("map.classify")?;
    let cell_m = match (cell_m, chart.metres_per_pixel()) {
        (Some(c), _) => c,
        (None, Some(c)) => c,
        (None, None) => {
            return Err(EnvError::Sidecar {
                path: chart.name.clone(),
                message: "no sidecar with metres_per_pixel; set map.cell_m".into(),
            });
        }
    };
    // Histogram of exact colours; charts with too many colours (photos, JPEG noise) are
    // quantised to 5 bits per channel first.
    // Charts are mostly runs of one colour: each run is counted with one hash.
    let mut hist: HashMap<[u8; 3], f64> = HashMap::new();
    for run in chart.pixels.chunk_by(|a, b| a == b) {
        *hist.entry(run[0]).or_insert(0.0) += run.len() as f64;
    }
    let quantise = hist.len() > 4096;
    let key = |p: [u8; 3]| {
        if quantise {
            [p[0] | 7, p[1] | 7, p[2] | 7]
        } else {
            p
        }
    };
    if quantise {
        let mut q: HashMap<[u8; 3], f64> = HashMap::new();
        for (c, n) in hist {
            *q.entry(key(c)).or_insert(0.0) += n;
        }
        hist = q;
    }
    let mut colours: Vec<([u8; 3], f64)> = hist.into_iter().collect();
    colours.sort_unstable_by_key(|(c, _)| *c); // deterministic order for the seeded k-means
    let points: Vec<[f64; 3]> = colours
        .iter()
        .map(|(c, _)| [f64::from(c[0]), f64::from(c[1]), f64::from(c[2])])
        .collect();
    let weights: Vec<f64> = colours.iter().map(|(_, n)| *n).collect();
    let mut rng = stream(0, "chart-kmeans", 0);
    let clustering = kmeans(
        &points,
        &weights,
        config.clusters,
        config.max_iterations,
        &mut rng,
    );
    let values: Vec<f32> = clustering
        .centroids
        .iter()
        .map(|c| label_colour(*c))
        .collect();
    let colour_value: HashMap<[u8; 3], f32> = colours
        .iter()
        .zip(&clustering.assignment)
        .map(|((c, _), &a)| (*c, values[a]))
        .collect();
    let total = chart.pixels.len() as f64;
    let mut clusters: Vec<ClusterLabel> = clustering
        .centroids
        .iter()
        .zip(&clustering.weights)
        .zip(&values)
        .map(|((c, w), v)| ClusterLabel {
            centroid: *c,
            class: match CellClass::of(*v) {
                CellClass::Coast => "coast",
                CellClass::Uncertain => "uncertain",
                CellClass::Water => "water",
            }
            .to_string(),
            value: *v,
            fraction: w / total,
        })
        .collect();
    clusters.sort_by(|a, b| b.fraction.total_cmp(&a.fraction));
    if !values.iter().any(|v| *v >= 1.0) {
        return Err(EnvError::NoWater(format!(
            "no colour cluster of chart {} looks like water (blue)",
            chart.name
        )));
    }
    let (w, h) = (chart.width, chart.height);
    let mut cells = vec![0.0f32; w * h];
    for row in 0..h {
        let iy = h - 1 - row; // image row 0 is north, map row 0 is south
        let out = &mut cells[iy * w..(iy + 1) * w];
        let mut col = 0;
        for run in chart.pixels[row * w..(row + 1) * w].chunk_by(|a, b| a == b) {
            let c = key(run[0]);
            let v = match colour_value.get(&c) {
                Some(v) => *v,
                None => {
                    values[nearest(
                        &clustering.centroids,
                        &[f64::from(c[0]), f64::from(c[1]), f64::from(c[2])],
                    )]
                }
            };
            out[col..col + run.len()].fill(v);
            col += run.len();
        }
    }
    let georef = chart.sidecar.as_ref().map(ChartSidecar::georef);
    let map = TerrainMap::from_values(w, h, cell_m, cells)?.with_source(chart.name.clone(), georef);
    Ok(Classification { map, clusters })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_follow_the_documented_rule() {
        assert_eq!(label_colour([24.0, 96.0, 168.0]), 1.0);
        assert_eq!(label_colour([120.0, 180.0, 216.0]), 1.0);
        assert_eq!(label_colour([168.0, 132.0, 96.0]), 0.0);
        assert_eq!(label_colour([60.0, 140.0, 60.0]), 0.0, "green land");
        assert_eq!(label_colour([10.0, 10.0, 10.0]), 0.0, "ink");
        let grey = label_colour([180.0, 180.0, 168.0]);
        assert!(grey > 0.0 && grey <= UNCERTAIN_MAX, "{grey}");
    }

    #[test]
    fn corrupt_image_is_an_error() {
        let e = Chart::from_bytes("bad.png", b"not a png at all", None).unwrap_err();
        assert!(e.to_string().contains("bad.png"), "{e}");
    }
}
