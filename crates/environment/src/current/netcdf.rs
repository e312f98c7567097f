//! Ocean-model currents from CF-NetCDF files (CMEMS `uo`/`vo`, HYCOM `water_u`/`water_v`,
//! or any CF-1.x file of the same shape), read with the pure-Rust `netcdf-reader` (classic
//! CDF-1/2/5 and NetCDF-4/HDF5 with deflate).
//!
//! - **Variables** are found by `standard_name` (`eastward_sea_water_velocity`,
//!   `northward_sea_water_velocity`, `upward_sea_water_velocity` and their `sea_water_x/y/z`
//!   and `surface_…` forms), else by the usual names (`uo`, `water_u`, `u`, …), unless
//!   `current.netcdf.u`/`v`/`w` name them.
//! - **Axes** are found by CF attributes, not by names: `axis`, `standard_name`, `units`
//!   (`degrees_east`, `degrees_north`, `<unit> since <date>`) and `positive` (`down` depths, `up`
//!   heights); any dimension order; descending axes and 0–360° longitudes are accepted.
//! - **Values** are unpacked (`scale_factor`, `add_offset`, `_Unsigned`) and masked
//!   (`_FillValue`, `missing_value`, `valid_min`/`valid_max`/`valid_range`); a value whose
//!   magnitude exceeds 100 m/s (the NetCDF default fill values among them) is no data too.
//! - **Frame**: longitude and latitude go to the chart's metres through its georeference; time
//!   to mission seconds from `current.netcdf.start_time`, read in the file's calendar.
//!
//! Only the part of the file over the chart (one node beyond each edge) and down to the
//! deepest level the current needs is read.

use std::path::Path;

use netcdf_reader::{NcFile, NcSliceInfo, NcSliceInfoElem, NcVariable};

use super::cftime::{TimeUnits, Timestamp};
use super::gridded::{Axis, GriddedCurrent, NoData};
use crate::error::{EnvError, Result};
use crate::map::TerrainMap;

/// Largest magnitude of a current value taken as data, m/s.
const MAX_PLAUSIBLE_MPS: f64 = 100.0;

/// What one dimension of a velocity variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Lon,
    Lat,
    Depth,
    Time,
    /// A dimension of size 1 that is none of the others.
    Extra,
}

/// The settings of one file read (from `current.netcdf`).
#[derive(Debug, Clone)]
pub struct NetcdfRequest<'a> {
    /// Eastward velocity variable (`None`: detected).
    pub u: Option<&'a str>,
    /// Northward velocity variable (`None`: detected).
    pub v: Option<&'a str>,
    /// Upward velocity variable (`None`: detected if present; `Some("none")`: ignored).
    pub w: Option<&'a str>,
    /// Mission time 0, in the file's calendar.
    pub start_time: &'a str,
    /// Factor on every velocity.
    pub scale: f64,
    /// No-data policy.
    pub no_data: NoData,
    /// Deepest depth the current must reach, metres.
    pub depth_max_m: f64,
}

impl<'a> NetcdfRequest<'a> {
    /// A request with the variables detected, no scaling and no-data refused.
    pub fn new(start_time: &'a str, depth_max_m: f64) -> Self {
        NetcdfRequest {
            u: None,
            v: None,
            w: None,
            start_time,
            scale: 1.0,
            no_data: NoData::Error,
            depth_max_m,
        }
    }
}

fn err(path: &Path, msg: impl std::fmt::Display) -> EnvError {
    EnvError::Current(format!("{}: {msg}", path.display()))
}

fn text_attr(var: &NcVariable, name: &str) -> Option<String> {
    var.attribute(name)
        .and_then(|a| a.value.as_string())
        .map(|s| s.trim().to_string())
}

/// The role of a coordinate variable from its CF attributes.
fn role_of(var: &NcVariable) -> Option<Role> {
    let axis = text_attr(var, "axis").map(|s| s.to_ascii_uppercase());
    let sn = text_attr(var, "standard_name")
        .unwrap_or_default()
        .to_ascii_lowercase();
    let units = text_attr(var, "units")
        .unwrap_or_default()
        .to_ascii_lowercase();
    let lon_units = [
        "degrees_east",
        "degree_east",
        "degree_e",
        "degrees_e",
        "degreee",
        "degreese",
    ];
    let lat_units = [
        "degrees_north",
        "degree_north",
        "degree_n",
        "degrees_n",
        "degreen",
        "degreesn",
    ];
    if axis.as_deref() == Some("X") || sn == "longitude" || lon_units.contains(&units.as_str()) {
        Some(Role::Lon)
    } else if axis.as_deref() == Some("Y")
        || sn == "latitude"
        || lat_units.contains(&units.as_str())
    {
        Some(Role::Lat)
    } else if axis.as_deref() == Some("T") || sn == "time" || units.contains(" since ") {
        Some(Role::Time)
    } else if axis.as_deref() == Some("Z")
        || var.attribute("positive").is_some()
        || sn == "depth"
        || sn == "height"
    {
        Some(Role::Depth)
    } else {
        None
    }
}

/// Metres per unit of a vertical coordinate.
fn length_unit(units: &str) -> Option<f64> {
    match units.trim().to_ascii_lowercase().as_str() {
        "m" | "meter" | "meters" | "metre" | "metres" => Some(1.0),
        "cm" | "centimeter" | "centimeters" => Some(0.01),
        "km" | "kilometer" | "kilometers" => Some(1000.0),
        _ => None,
    }
}

/// Metres per second per unit of a velocity.
fn speed_unit(units: &str) -> Option<f64> {
    let u: String = units
        .trim()
        .to_ascii_lowercase()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    match u.as_str() {
        "m s-1" | "m/s" | "m s**-1" | "m.s-1" | "m s^-1" | "meter/sec" | "meters/second"
        | "metre/second" | "metres/second" | "meter second-1" | "m sec-1" => Some(1.0),
        "cm s-1" | "cm/s" | "cm s**-1" | "cm.s-1" | "centimeter/sec" | "cm sec-1" => Some(0.01),
        _ => None,
    }
}

/// The velocity variable named or detected for one component.
fn find_variable<'f>(
    file: &'f NcFile,
    path: &Path,
    asked: Option<&str>,
    standard_names: &[&str],
    names: &[&str],
    what: &str,
    required: bool,
) -> Result<Option<&'f NcVariable>> {
    let vars = file.variables().map_err(|e| err(path, e))?;
    if let Some(name) = asked {
        return vars
            .iter()
            .find(|v| v.name() == name)
            .map(Some)
            .ok_or_else(|| {
                let all: Vec<&str> = vars.iter().map(|v| v.name()).collect();
                err(
                    path,
                    format!(
                        "no variable `{name}` ({what}); the file has {}",
                        all.join(", ")
                    ),
                )
            });
    }
    let by_sn: Vec<&NcVariable> = vars
        .iter()
        .filter(|v| {
            text_attr(v, "standard_name")
                .is_some_and(|s| standard_names.contains(&s.to_ascii_lowercase().as_str()))
        })
        .collect();
    let found: Vec<&NcVariable> = if by_sn.is_empty() {
        vars.iter().filter(|v| names.contains(&v.name())).collect()
    } else {
        by_sn
    };
    match found.as_slice() {
        [one] => Ok(Some(*one)),
        [] if !required => Ok(None),
        [] => Err(err(
            path,
            format!(
                "no {what} variable found (standard_name {} or a name among {}); name it with \
                 current.netcdf.{}",
                standard_names.join(" / "),
                names.join(", "),
                &what[..1]
            ),
        )),
        many => {
            let list: Vec<&str> = many.iter().map(|v| v.name()).collect();
            Err(err(
                path,
                format!(
                    "several {what} variables ({}); choose one with current.netcdf.{}",
                    list.join(", "),
                    &what[..1]
                ),
            ))
        }
    }
}

/// One dimension of the velocity variables: its role, the index range read and the axis.
struct Dim {
    role: Role,
    /// First index read and count, in the file's order.
    start: usize,
    count: usize,
    /// Whether the file's order is descending (reversed when building the grid).
    reversed: bool,
    /// Axis values in the grid's frame (metres, seconds), ascending, for the range read.
    values: Vec<f64>,
}

/// Reads a CF-NetCDF current over `map` (see the module documentation).
pub fn load(path: &Path, map: &TerrainMap, req: &NetcdfRequest<'_>) -> Result<GriddedCurrent> {
    let geo = map.georef().copied().ok_or_else(|| {
        err(
            path,
            format!(
                "the chart `{}` has no georeference (latitude/longitude): a NetCDF current \
                 needs a chart with a sidecar giving its corners",
                map.source()
            ),
        )
    })?;
    let start = Timestamp::parse(req.start_time)
        .map_err(|e| EnvError::Current(format!("current.netcdf.start_time: {e}")))?;
    let file = NcFile::open(path).map_err(|e| err(path, e))?;
    let u = find_variable(
        &file,
        path,
        req.u,
        &[
            "eastward_sea_water_velocity",
            "sea_water_x_velocity",
            "surface_eastward_sea_water_velocity",
        ],
        &["uo", "water_u", "u", "U", "ucur", "uvel"],
        "u (eastward velocity)",
        true,
    )?
    .ok_or_else(|| err(path, "no u variable"))?;
    let v = find_variable(
        &file,
        path,
        req.v,
        &[
            "northward_sea_water_velocity",
            "sea_water_y_velocity",
            "surface_northward_sea_water_velocity",
        ],
        &["vo", "water_v", "v", "V", "vcur", "vvel"],
        "v (northward velocity)",
        true,
    )?
    .ok_or_else(|| err(path, "no v variable"))?;
    let w = match req.w {
        Some("none") => None,
        asked => find_variable(
            &file,
            path,
            asked,
            &["upward_sea_water_velocity", "sea_water_z_velocity"],
            &["wo", "water_w", "w", "W"],
            "w (upward velocity)",
            asked.is_some(),
        )?,
    };
    for other in std::iter::once(v).chain(w) {
        let same = other
            .dimensions()
            .iter()
            .map(|d| &d.name)
            .eq(u.dimensions().iter().map(|d| &d.name));
        if !same {
            return Err(err(
                path,
                format!(
                    "`{}` and `{}` have different dimensions ({:?} against {:?})",
                    u.name(),
                    other.name(),
                    other
                        .dimensions()
                        .iter()
                        .map(|d| &d.name)
                        .collect::<Vec<_>>(),
                    u.dimensions().iter().map(|d| &d.name).collect::<Vec<_>>()
                ),
            ));
        }
    }
    // The role and range of each dimension.
    let (lon_c, lat_c) = {
        let c = geo.to_latlon(0.5 * map.width_m(), 0.5 * map.height_m());
        (c.lon, c.lat)
    };
    let mut dims: Vec<Dim> = Vec::new();
    for d in u.dimensions() {
        let cv = file.coordinate_variable(&d.name).map_err(|_| {
            err(
                path,
                format!(
                    "dimension `{}` of `{}` has no coordinate variable: only regular (1-D) axes \
                     are supported; regrid a curvilinear grid first (e.g. `cdo remapbil`)",
                    d.name,
                    u.name()
                ),
            )
        })?;
        let Some(role) = role_of(cv) else {
            if d.size == 1 {
                // A degenerate extra dimension (an ensemble member, say): its one index is read.
                dims.push(Dim {
                    role: Role::Extra,
                    start: 0,
                    count: 1,
                    reversed: false,
                    values: vec![],
                });
                continue;
            }
            return Err(err(
                path,
                format!(
                    "dimension `{}` of `{}` is neither longitude, latitude, depth nor time (no \
                     axis, standard_name, units or positive attribute says so)",
                    d.name,
                    u.name()
                ),
            ));
        };
        if dims.iter().any(|x| x.role == role) {
            return Err(err(
                path,
                format!("two dimensions of `{}` are {role:?} axes", u.name()),
            ));
        }
        let raw: Vec<f64> = file
            .read_variable_as_f64(cv.name())
            .map_err(|e| err(path, e))?
            .iter()
            .copied()
            .collect();
        let units = text_attr(cv, "units").unwrap_or_default();
        // Values in the grid's frame, in the file's order.
        let framed: Vec<f64> = match role {
            Role::Lon => raw
                .iter()
                .map(|&lon| {
                    let lon = lon - 360.0 * ((lon - lon_c + 180.0) / 360.0).floor();
                    geo.to_local(crate::geo::LatLon { lat: lat_c, lon }).0
                })
                .collect(),
            Role::Lat => raw
                .iter()
                .map(|&lat| geo.to_local(crate::geo::LatLon { lat, lon: lon_c }).1)
                .collect(),
            Role::Depth => {
                let f = length_unit(&units).ok_or_else(|| {
                    err(
                        path,
                        format!(
                            "vertical axis `{}` has units `{units}` (m, cm or km expected)",
                            cv.name()
                        ),
                    )
                })?;
                let sign = match text_attr(cv, "positive")
                    .map(|s| s.to_ascii_lowercase())
                    .as_deref()
                {
                    Some("up") => -1.0,
                    Some("down") | None => 1.0,
                    Some(other) => {
                        return Err(err(
                            path,
                            format!("vertical axis `{}` has positive = `{other}`", cv.name()),
                        ));
                    }
                };
                raw.iter().map(|&z| sign * f * z).collect()
            }
            Role::Time => {
                let tu = TimeUnits::parse(&units, text_attr(cv, "calendar").as_deref())
                    .map_err(|e| err(path, format!("time axis `{}`: {e}", cv.name())))?;
                let t0 = tu
                    .value_of(&start)
                    .map_err(|e| EnvError::Current(format!("current.netcdf.start_time: {e}")))?;
                raw.iter().map(|&t| (t - t0) * tu.unit_s).collect()
            }
            Role::Extra => unreachable!("extra dimensions have no role attribute"),
        };
        let n = framed.len();
        let reversed = n >= 2 && framed[n - 1] < framed[0];
        let mut asc = framed.clone();
        if reversed {
            asc.reverse();
        }
        Axis::new(
            asc.clone(),
            &format!("{role:?} (`{}`)", cv.name()).to_lowercase(),
        )?;
        // The range read: the chart (one node beyond), the depths down to the first at or below
        // depth_max_m; all times.
        let (lo, hi) = match role {
            Role::Lon | Role::Lat => {
                let extent = if role == Role::Lon {
                    map.width_m()
                } else {
                    map.height_m()
                };
                let lo = asc.partition_point(|&x| x <= 0.0).saturating_sub(1);
                let hi = asc.partition_point(|&x| x < extent).min(n - 1);
                (lo, hi.max(lo))
            }
            Role::Depth => (0, asc.partition_point(|&z| z < req.depth_max_m).min(n - 1)),
            Role::Time | Role::Extra => (0, n - 1),
        };
        let values = asc[lo..=hi].to_vec();
        let count = hi - lo + 1;
        let start = if reversed { n - 1 - hi } else { lo };
        dims.push(Dim {
            role,
            start,
            count,
            reversed,
            values,
        });
    }
    for needed in [Role::Lon, Role::Lat] {
        if !dims.iter().any(|d| d.role == needed) {
            return Err(err(
                path,
                format!("`{}` has no {needed:?} dimension", u.name()),
            ));
        }
    }
    let sel = NcSliceInfo {
        selections: dims
            .iter()
            .map(|d| NcSliceInfoElem::Slice {
                start: d.start as u64,
                end: (d.start + d.count) as u64,
                step: 1,
            })
            .collect(),
    };
    // Where index `k` of each axis, ascending, lies in the slab read (reversed axes flipped;
    // a missing axis is one index): the reorder to (time, depth, y, x) of every variable.
    let offsets = |r: Role| -> Vec<usize> {
        let Some(i) = dims.iter().position(|d| d.role == r) else {
            return vec![0];
        };
        let stride: usize = dims[i + 1..].iter().map(|d| d.count).product();
        let n = dims[i].count;
        (0..n)
            .map(|k| stride * if dims[i].reversed { n - 1 - k } else { k })
            .collect()
    };
    let (ot, oz, oy, ox) = (
        offsets(Role::Time),
        offsets(Role::Depth),
        offsets(Role::Lat),
        offsets(Role::Lon),
    );
    let read = |var: &NcVariable| -> Result<Vec<f32>> {
        let units = text_attr(var, "units").unwrap_or_default();
        let f = speed_unit(&units).ok_or_else(|| {
            err(
                path,
                format!(
                    "`{}` has units `{units}` (m s-1, m/s or cm s-1 expected)",
                    var.name()
                ),
            )
        })? * req.scale;
        let data = file
            .read_variable_slice_unpacked_masked(var.name(), &sel)
            .map_err(|e| err(path, format!("reading `{}`: {e}", var.name())))?;
        let flat: Vec<f64> = data.iter().copied().collect();
        let sign = if var.name() == w.map_or("", |w| w.name()) {
            -1.0
        } else {
            1.0
        };
        let mut out = Vec::with_capacity(ot.len() * oz.len() * oy.len() * ox.len());
        for &t in &ot {
            for &z in &oz {
                for &y in &oy {
                    for &x in &ox {
                        let raw = flat[t + z + y + x];
                        let val = sign * f * raw;
                        out.push(
                            if raw.is_finite() && raw.abs() * f.abs() <= MAX_PLAUSIBLE_MPS {
                                val as f32
                            } else {
                                f32::NAN
                            },
                        );
                    }
                }
            }
        }
        Ok(out)
    };
    let (uu, vv) = (read(u)?, read(v)?);
    let ww = w.map(read).transpose()?;
    let axis = |r: Role, default: f64| -> Vec<f64> {
        dims.iter()
            .find(|d| d.role == r)
            .map_or(vec![default], |d| d.values.clone())
    };
    let name = format!(
        "{} ({}{}{})",
        path.display(),
        u.name(),
        format_args!(", {}", v.name()),
        w.map_or(String::new(), |w| format!(", {}", w.name()))
    );
    let mut field = GriddedCurrent::new(
        Axis::new(axis(Role::Lon, 0.0), "longitude")?,
        Axis::new(axis(Role::Lat, 0.0), "latitude")?,
        Axis::new(axis(Role::Depth, 0.0), "depth")?,
        Axis::new(axis(Role::Time, 0.0), "time")?,
        uu,
        vv,
        ww,
        name,
    )?
    .with_labels(
        Some(geo),
        format!("current.netcdf.start_time ({})", req.start_time),
    );
    if req.no_data == NoData::Nearest {
        field.fill_nearest()?;
    }
    Ok(field)
}
