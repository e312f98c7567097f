//! The standard orienteering formats a network file may also be written in (SPEC §6), read
//! into the native [`NetworkFile`] and detected by content:
//!
//! - **OPLib / TSPLIB** (`TYPE : OP`): a `KEY : VALUE` header (`NAME`, `TYPE`, `DIMENSION`,
//!   `COST_LIMIT`, `EDGE_WEIGHT_TYPE`), `NODE_COORD_SECTION` (`id x y`), `NODE_SCORE_SECTION`
//!   (`id score`), `DEPOT_SECTION` (the depot's id, then `-1`), `EOF`. The route is a closed tour
//!   from the depot. Distances are TSPLIB's integer functions of the coordinates: `EUC_2D`
//!   (`nint` of the Euclidean distance), `CEIL_2D` (its ceiling), `ATT` (pseudo-Euclidean),
//!   `GEO` (great-circle kilometres on TSPLIB's sphere, coordinates as `DDD.MM`), `MAN_2D`,
//!   `MAX_2D`; `EUC_2D` is what OPLib uses. `EDGE_WEIGHT_TYPE : EXPLICIT` gives the distances
//!   as a matrix in `EDGE_WEIGHT_SECTION`, in any of TSPLIB's symmetric `EDGE_WEIGHT_FORMAT`s
//!   (`FULL_MATRIX`, `UPPER_ROW`, `LOWER_ROW`, `UPPER_DIAG_ROW`, `LOWER_DIAG_ROW` and the `_COL`
//!   ones), nodes `1..=DIMENSION` in matrix order, placed by `DISPLAY_DATA_SECTION` when given.
//!   `TSPSOL` (the TSP tour length the cost limit was drawn from) is read and ignored.
//! - **Tsiligirides / Chao** text: a first line `T_max P` (the budget and the number of paths;
//!   only `P = 1` is an orienteering instance), then one `x y score` line per point; the first
//!   point is the start, the second the end. Distances are Euclidean, not rounded.
//!
//! **Decisions.** Both become complete graphs with `speed_mps = 1` (the budget is a distance),
//! `untasked_edge_weight = 0` and node tasks valued at their scores (a score of 0 is no task).
//! OPLib distances are written on every edge (`distance_m`), so the network's times are the
//! instance's own integers; GEO coordinates are placed at `x` = longitude, `y` = latitude (in
//! radians × 1000, for drawing only). An EXPLICIT instance without display data has no
//! positions: its nodes are drawn on a circle (positions for drawing only, every edge's
//! distance is the matrix's); an asymmetric `FULL_MATRIX` is refused, the network being
//! undirected.

use super::{EdgeRecord, NetworkFile, NodeRecord, TaskRecord};

/// Most nodes a standard instance may have: its complete graph has `n(n−1)/2` edges (50 million
/// at this size), beyond what the TAR's representation is for.
pub const MAX_NODES: usize = 10_000;

/// A network file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The native JSON network file.
    Json,
    /// The native network file in TOML.
    Toml,
    /// OPLib / TSPLIB `TYPE : OP`.
    Oplib,
    /// Tsiligirides / Chao text.
    Tsiligirides,
}

impl Format {
    /// Its name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Json => "JSON network file",
            Format::Toml => "TOML network file",
            Format::Oplib => "OPLib/TSPLIB file",
            Format::Tsiligirides => "Tsiligirides/Chao file",
        }
    }
}

/// The format of a file holding `text` with extension `ext`: a `.toml` file is TOML and a
/// `.json` file JSON whatever they hold; otherwise JSON when it starts with `{`, OPLib when its
/// first line is a TSPLIB `KEY : VALUE` line, Tsiligirides/Chao when its first line is two
/// numbers and its second three, and JSON (the native format, whose parser then says what is
/// wrong) for anything else.
pub fn detect(text: &str, ext: Option<&str>) -> Format {
    match ext.map(str::to_ascii_lowercase).as_deref() {
        Some("toml") => return Format::Toml,
        Some("json") => return Format::Json,
        _ => {}
    }
    let trimmed = text.trim_start_matches('\u{feff}').trim_start();
    if trimmed.starts_with('{') {
        return Format::Json;
    }
    let mut lines = trimmed.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next().unwrap_or("");
    if let Some((key, _)) = first.split_once(':') {
        let key = key.trim();
        if !key.is_empty() && key.chars().all(|c| c.is_ascii_uppercase() || c == '_') {
            return Format::Oplib;
        }
    }
    let numbers = |l: &str| l.split_whitespace().all(|t| t.parse::<f64>().is_ok());
    let count = |l: &str| l.split_whitespace().count();
    if numbers(first) && count(first) == 2 {
        if let Some(second) = lines.next() {
            if numbers(second) && count(second) == 3 {
                return Format::Tsiligirides;
            }
        }
    }
    Format::Json
}

/// A TSPLIB distance function (`EDGE_WEIGHT_TYPE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeWeightType {
    /// `nint` of the Euclidean distance.
    Euc2d,
    /// Ceiling of the Euclidean distance.
    Ceil2d,
    /// TSPLIB's pseudo-Euclidean distance (the `att` instances).
    Att,
    /// Great-circle distance on TSPLIB's sphere, coordinates `DDD.MM` (degrees and minutes).
    Geo,
    /// `nint` of the Manhattan distance.
    Man2d,
    /// `nint` of the larger coordinate difference.
    Max2d,
}

impl EdgeWeightType {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "EUC_2D" => Self::Euc2d,
            "CEIL_2D" => Self::Ceil2d,
            "ATT" => Self::Att,
            "GEO" => Self::Geo,
            "MAN_2D" => Self::Man2d,
            "MAX_2D" => Self::Max2d,
            _ => return None,
        })
    }

    /// The TSPLIB distance of points `a` and `b` (as the TSPLIB documentation defines it: `nint(x)
    /// = (int)(x + 0.5)`).
    pub fn distance(self, a: (f64, f64), b: (f64, f64)) -> f64 {
        let nint = |x: f64| (x + 0.5).floor();
        let (dx, dy) = (a.0 - b.0, a.1 - b.1);
        match self {
            Self::Euc2d => nint(dx.hypot(dy)),
            Self::Ceil2d => dx.hypot(dy).ceil(),
            Self::Att => {
                let r = ((dx * dx + dy * dy) / 10.0).sqrt();
                let t = nint(r);
                if t < r { t + 1.0 } else { t }
            }
            Self::Geo => {
                let (lat_a, lon_a) = geo_radians(a);
                let (lat_b, lon_b) = geo_radians(b);
                const RRR: f64 = 6378.388;
                let q1 = (lon_a - lon_b).cos();
                let q2 = (lat_a - lat_b).cos();
                let q3 = (lat_a + lat_b).cos();
                let arc = (0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)).clamp(-1.0, 1.0);
                (RRR * arc.acos() + 1.0).trunc()
            }
            Self::Man2d => nint(dx.abs() + dy.abs()),
            Self::Max2d => nint(dx.abs()).max(nint(dy.abs())),
        }
    }
}

/// How an `EXPLICIT` distance matrix is written (`EDGE_WEIGHT_FORMAT`); the column formats of
/// a symmetric matrix are the transposed row formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum MatrixFormat {
    Full,
    /// Strictly above the diagonal, row by row (`UPPER_ROW`, `LOWER_COL`).
    UpperRow,
    /// Strictly below the diagonal, row by row (`LOWER_ROW`, `UPPER_COL`).
    LowerRow,
    /// Above and on the diagonal (`UPPER_DIAG_ROW`, `LOWER_DIAG_COL`).
    UpperDiagRow,
    /// Below and on the diagonal (`LOWER_DIAG_ROW`, `UPPER_DIAG_COL`).
    LowerDiagRow,
}

impl MatrixFormat {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "FULL_MATRIX" => Self::Full,
            "UPPER_ROW" | "LOWER_COL" => Self::UpperRow,
            "LOWER_ROW" | "UPPER_COL" => Self::LowerRow,
            "UPPER_DIAG_ROW" | "LOWER_DIAG_COL" => Self::UpperDiagRow,
            "LOWER_DIAG_ROW" | "UPPER_DIAG_COL" => Self::LowerDiagRow,
            _ => return None,
        })
    }

    /// The `(row, column)` of each value in file order, for `n` nodes.
    fn cells(self, n: usize) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for i in 0..n {
            let cols = match self {
                Self::Full => 0..n,
                Self::UpperRow => i + 1..n,
                Self::LowerRow => 0..i,
                Self::UpperDiagRow => i..n,
                Self::LowerDiagRow => 0..i + 1,
            };
            out.extend(cols.map(|j| (i, j)));
        }
        out
    }

    /// The full symmetric `n × n` matrix of `values`; errors when their number is wrong, a
    /// value is negative, or a full matrix is not symmetric.
    fn matrix(self, n: usize, values: &[f64]) -> Result<Vec<f64>, String> {
        let needed = match self {
            Self::Full => n * n,
            Self::UpperRow | Self::LowerRow => n * (n - 1) / 2,
            Self::UpperDiagRow | Self::LowerDiagRow => n * (n + 1) / 2,
        };
        if values.len() != needed {
            return Err(format!(
                "EDGE_WEIGHT_SECTION has {} values; its EDGE_WEIGHT_FORMAT for DIMENSION {n} needs {needed}",
                values.len()
            ));
        }
        let cells = self.cells(n);
        let mut d = vec![f64::NAN; n * n];
        for (&(i, j), &v) in cells.iter().zip(values) {
            if v < 0.0 {
                return Err(format!(
                    "EDGE_WEIGHT_SECTION: distance {v} between nodes {} and {} (allowed: ≥ 0)",
                    i + 1,
                    j + 1
                ));
            }
            if self == Self::Full && j < i && d[j * n + i] != v {
                return Err(format!(
                    "EDGE_WEIGHT_SECTION: nodes {} and {} are {} apart one way and {v} the other \
                     (the network is undirected: the matrix must be symmetric)",
                    j + 1,
                    i + 1,
                    d[j * n + i]
                ));
            }
            d[i * n + j] = v;
            d[j * n + i] = v;
        }
        Ok(d)
    }
}

/// TSPLIB's GEO coordinates `(DDD.MM, DDD.MM)` in radians (with its π = 3.141592).
fn geo_radians(p: (f64, f64)) -> (f64, f64) {
    // TSPLIB's own truncated π (not `std::f64::consts::PI`): its published distances use it.
    #[allow(clippy::approx_constant)]
    const PI: f64 = 3.141_592;
    let conv = |x: f64| {
        let deg = x.trunc();
        let min = x - deg;
        PI * (deg + 5.0 * min / 3.0) / 180.0
    };
    (conv(p.0), conv(p.1))
}

/// A standard instance: the network file it reads as, and the instance's name (OPLib's
/// `NAME`; the distances of every edge are already in the file).
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    /// The network file it reads as.
    pub file: NetworkFile,
    /// `NAME` of an OPLib file.
    pub name: Option<String>,
}

/// Reads an OPLib / TSPLIB `TYPE : OP` instance; errors name the line and what is wrong.
pub fn parse_oplib(text: &str) -> Result<Instance, String> {
    #[derive(PartialEq)]
    enum Section {
        Header,
        Coords,
        Scores,
        Depot,
        Weights,
        Display,
    }
    let mut section = Section::Header;
    let (mut explicit, mut matrix_format) = (false, None::<MatrixFormat>);
    let mut weights: Vec<f64> = Vec::new();
    let mut display: Vec<(i64, f64, f64)> = Vec::new();
    let (mut name, mut kind, mut dimension, mut cost_limit, mut weight_type) =
        (None, None, None::<usize>, None::<f64>, None);
    let mut coords: Vec<(i64, f64, f64)> = Vec::new();
    let mut scores: Vec<(i64, f64)> = Vec::new();
    let mut depots: Vec<i64> = Vec::new();
    let mut depot_ended = false;
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim().trim_start_matches('\u{feff}');
        let at = |m: String| format!("line {}: {m}", n + 1);
        if line.is_empty() {
            continue;
        }
        if line == "EOF" {
            break;
        }
        let upper_key = line
            .split(|c: char| c == ':' || c.is_whitespace())
            .next()
            .unwrap_or("");
        let is_keyword = !upper_key.is_empty()
            && upper_key
                .chars()
                .all(|c| c.is_ascii_uppercase() || c == '_' || c.is_ascii_digit())
            && upper_key
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_uppercase());
        if is_keyword {
            match upper_key {
                "NODE_COORD_SECTION" => section = Section::Coords,
                "NODE_SCORE_SECTION" => section = Section::Scores,
                "DEPOT_SECTION" => section = Section::Depot,
                "EDGE_WEIGHT_SECTION" => section = Section::Weights,
                "DISPLAY_DATA_SECTION" => section = Section::Display,
                "EDGE_DATA_SECTION" | "FIXED_EDGES_SECTION" => {
                    return Err(at(format!(
                        "{upper_key} is not supported (give NODE_COORD_SECTION with a \
                         coordinate EDGE_WEIGHT_TYPE, or an EXPLICIT EDGE_WEIGHT_SECTION)"
                    )));
                }
                _ => {
                    let Some((key, value)) = line.split_once(':') else {
                        return Err(at(format!("`{line}`: expected `KEY : VALUE`")));
                    };
                    let (key, value) = (key.trim(), value.trim());
                    section = Section::Header;
                    match key {
                        "NAME" => name = Some(value.to_string()),
                        "TYPE" => kind = Some(value.to_string()),
                        "COMMENT" => {}
                        "DIMENSION" => {
                            dimension = Some(value.parse().map_err(|_| {
                                at(format!("DIMENSION = `{value}` (expected a whole number)"))
                            })?)
                        }
                        "COST_LIMIT" => {
                            let c: f64 = value.parse().map_err(|_| {
                                at(format!("COST_LIMIT = `{value}` (expected a number)"))
                            })?;
                            if !(c.is_finite() && c > 0.0) {
                                return Err(at(format!("COST_LIMIT = {c} (allowed: > 0)")));
                            }
                            cost_limit = Some(c);
                        }
                        "EDGE_WEIGHT_TYPE" if value == "EXPLICIT" => explicit = true,
                        "EDGE_WEIGHT_TYPE" => {
                            weight_type = Some(EdgeWeightType::parse(value).ok_or_else(|| {
                                at(format!(
                                    "EDGE_WEIGHT_TYPE = {value} (supported: EUC_2D, CEIL_2D, \
                                     ATT, GEO, MAN_2D, MAX_2D, EXPLICIT)"
                                ))
                            })?)
                        }
                        "EDGE_WEIGHT_FORMAT" if value == "FUNCTION" => {}
                        "EDGE_WEIGHT_FORMAT" => {
                            matrix_format = Some(MatrixFormat::parse(value).ok_or_else(|| {
                                at(format!(
                                    "EDGE_WEIGHT_FORMAT = {value} (supported: FULL_MATRIX, \
                                     UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW, LOWER_DIAG_ROW, \
                                     UPPER_COL, LOWER_COL, UPPER_DIAG_COL, LOWER_DIAG_COL)"
                                ))
                            })?)
                        }
                        "TSPSOL" => {}
                        "NODE_COORD_TYPE" if value == "TWOD_COORDS" => {}
                        "DISPLAY_DATA_TYPE" | "EDGE_DATA_FORMAT" => {}
                        other => {
                            return Err(at(format!("unknown keyword `{other}`")));
                        }
                    }
                }
            }
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        let num = |s: &str| -> Result<f64, String> {
            let v: f64 = s
                .parse()
                .map_err(|_| at(format!("`{s}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(at(format!("`{s}` is not finite")))
            }
        };
        let id = |s: &str| -> Result<i64, String> {
            s.parse()
                .map_err(|_| at(format!("`{s}` is not a node id (a whole number)")))
        };
        match section {
            Section::Header => return Err(at(format!("`{line}`: expected `KEY : VALUE`"))),
            Section::Coords | Section::Display => {
                if fields.len() != 3 {
                    return Err(at(format!(
                        "`{line}`: a coordinate line is `id x y` (3 fields, found {})",
                        fields.len()
                    )));
                }
                let point = (id(fields[0])?, num(fields[1])?, num(fields[2])?);
                if section == Section::Coords {
                    coords.push(point);
                } else {
                    display.push(point);
                }
            }
            Section::Weights => {
                for f in fields {
                    weights.push(num(f)?);
                }
            }
            Section::Scores => {
                if fields.len() != 2 {
                    return Err(at(format!(
                        "`{line}`: a score line is `id score` (2 fields, found {})",
                        fields.len()
                    )));
                }
                let s = num(fields[1])?;
                if s < 0.0 {
                    return Err(at(format!("score {s} (allowed: ≥ 0)")));
                }
                scores.push((id(fields[0])?, s));
            }
            Section::Depot => {
                for f in fields {
                    let d = id(f)?;
                    if d == -1 {
                        depot_ended = true;
                    } else if depot_ended {
                        return Err(at("a depot after the section's closing -1".into()));
                    } else {
                        depots.push(d);
                    }
                }
            }
        }
    }
    match kind.as_deref() {
        Some("OP") => {}
        Some(other) => {
            return Err(format!(
                "TYPE : {other} is not an orienteering instance (expected TYPE : OP)"
            ));
        }
        None => return Err("no TYPE (expected TYPE : OP)".into()),
    }
    let cost_limit = cost_limit.ok_or("no COST_LIMIT")?;
    let dimension = dimension.ok_or("no DIMENSION")?;
    if !(2..=MAX_NODES).contains(&dimension) {
        return Err(format!(
            "DIMENSION = {dimension} (allowed: 2 to {MAX_NODES}; the network is a complete graph)"
        ));
    }
    // The distances: the coordinate function, or the explicit matrix (nodes in matrix order,
    // placed by the display data, else on a circle).
    enum Distances {
        Function(EdgeWeightType),
        Matrix(Vec<f64>),
    }
    let distances = if explicit {
        let format =
            matrix_format.ok_or("EDGE_WEIGHT_TYPE : EXPLICIT without EDGE_WEIGHT_FORMAT")?;
        if weights.is_empty() {
            return Err("EDGE_WEIGHT_TYPE : EXPLICIT without EDGE_WEIGHT_SECTION".into());
        }
        let matrix = format.matrix(dimension, &weights)?;
        if coords.is_empty() {
            coords = if display.is_empty() {
                (0..dimension)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / dimension as f64;
                        (k as i64 + 1, 1000.0 * a.cos(), 1000.0 * a.sin())
                    })
                    .collect()
            } else {
                display
            };
        }
        Distances::Matrix(matrix)
    } else {
        if !weights.is_empty() {
            return Err("EDGE_WEIGHT_SECTION given, but EDGE_WEIGHT_TYPE is not EXPLICIT".into());
        }
        Distances::Function(weight_type.ok_or("no EDGE_WEIGHT_TYPE")?)
    };
    if coords.len() != dimension {
        return Err(format!(
            "{} has {} nodes, DIMENSION says {dimension}",
            if matches!(distances, Distances::Matrix(_)) {
                "DISPLAY_DATA_SECTION"
            } else {
                "NODE_COORD_SECTION"
            },
            coords.len()
        ));
    }
    let mut score_of = std::collections::HashMap::new();
    for &(i, s) in &scores {
        if !coords.iter().any(|c| c.0 == i) {
            return Err(format!("NODE_SCORE_SECTION: unknown node {i}"));
        }
        if score_of.insert(i, s).is_some() {
            return Err(format!("NODE_SCORE_SECTION: node {i} scored twice"));
        }
    }
    if scores.len() != dimension {
        return Err(format!(
            "NODE_SCORE_SECTION has {} scores, DIMENSION says {dimension}",
            scores.len()
        ));
    }
    let depot = match depots.as_slice() {
        [] => coords[0].0,
        [d] => *d,
        _ => {
            return Err(format!(
                "{} depots (one is an orienteering instance)",
                depots.len()
            ));
        }
    };
    if !coords.iter().any(|c| c.0 == depot) {
        return Err(format!("DEPOT_SECTION: unknown node {depot}"));
    }
    let place = |x: f64, y: f64| match distances {
        Distances::Function(EdgeWeightType::Geo) => {
            let (lat, lon) = geo_radians((x, y));
            (lon * 1000.0, lat * 1000.0)
        }
        _ => (x, y),
    };
    let nodes = coords
        .iter()
        .map(|&(i, x, y)| {
            let (px, py) = place(x, y);
            let s = score_of.get(&i).copied().unwrap_or(0.0);
            NodeRecord {
                id: i,
                x: px,
                y: py,
                z: 0.0,
                task: (s > 0.0).then(|| TaskRecord {
                    value: Some(s),
                    ..TaskRecord::default()
                }),
            }
        })
        .collect();
    let mut edges = Vec::with_capacity(dimension * dimension.saturating_sub(1) / 2);
    for a in 0..coords.len() {
        for b in a + 1..coords.len() {
            let (ca, cb) = (coords[a], coords[b]);
            let distance = match &distances {
                Distances::Matrix(d) => d[a * dimension + b],
                Distances::Function(t) => t.distance((ca.1, ca.2), (cb.1, cb.2)),
            };
            edges.push(EdgeRecord {
                from: ca.0,
                to: cb.0,
                distance_m: Some(distance),
                task: None,
            });
        }
    }
    Ok(Instance {
        file: NetworkFile {
            speed_mps: 1.0,
            budget_s: cost_limit,
            start: depot,
            destination: depot,
            untasked_edge_weight: 0.0,
            nodes,
            edges,
            complete: true,
            proven_optimum: None,
        },
        name,
    })
}

/// Reads a Tsiligirides / Chao instance (`T_max P`, then `x y score` per point; start first,
/// end second). Node ids are the points' indices from 0.
pub fn parse_tsiligirides(text: &str) -> Result<Instance, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(n, l)| (n + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());
    let num = |n: usize, s: &str| -> Result<f64, String> {
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("line {n}: `{s}` is not a number")),
        }
    };
    let (n0, head) = lines.next().ok_or("empty file")?;
    let h: Vec<&str> = head.split_whitespace().collect();
    if h.len() != 2 {
        return Err(format!(
            "line {n0}: the first line is `T_max P` (2 fields, found {})",
            h.len()
        ));
    }
    let budget = num(n0, h[0])?;
    if budget <= 0.0 {
        return Err(format!("line {n0}: T_max = {budget} (allowed: > 0)"));
    }
    let paths = num(n0, h[1])?;
    if paths != 1.0 {
        return Err(format!(
            "line {n0}: P = {paths} paths (only single-path orienteering instances, P = 1)"
        ));
    }
    let mut nodes = Vec::new();
    for (n, l) in lines {
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() != 3 {
            return Err(format!(
                "line {n}: a point is `x y score` (3 fields, found {})",
                f.len()
            ));
        }
        let (x, y, s) = (num(n, f[0])?, num(n, f[1])?, num(n, f[2])?);
        if s < 0.0 {
            return Err(format!("line {n}: score {s} (allowed: ≥ 0)"));
        }
        nodes.push(NodeRecord {
            id: nodes.len() as i64,
            x,
            y,
            z: 0.0,
            task: (s > 0.0).then(|| TaskRecord {
                value: Some(s),
                ..TaskRecord::default()
            }),
        });
    }
    if nodes.len() > MAX_NODES {
        return Err(format!(
            "{} points (at most {MAX_NODES}; the network is a complete graph)",
            nodes.len()
        ));
    }
    if nodes.len() < 2 {
        return Err(format!(
            "{} point(s): an instance needs a start and an end",
            nodes.len()
        ));
    }
    Ok(Instance {
        file: NetworkFile {
            speed_mps: 1.0,
            budget_s: budget,
            start: 0,
            destination: 1,
            untasked_edge_weight: 0.0,
            nodes,
            edges: Vec::new(),
            complete: true,
            proven_optimum: None,
        },
        name: None,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[allow(clippy::approx_constant)]
    const TSPLIB_PI: f64 = 3.141_592;

    #[test]
    fn tsplib_distances_as_defined() {
        use EdgeWeightType::*;
        // nint rounds halves up; CEIL_2D always up.
        assert_eq!(Euc2d.distance((0.0, 0.0), (3.0, 4.4)), 5.0);
        assert_eq!(Euc2d.distance((0.0, 0.0), (0.0, 2.5)), 3.0);
        assert_eq!(Ceil2d.distance((0.0, 0.0), (3.0, 4.01)), 6.0);
        // ATT: r = sqrt(100 / 10) = 3.162…, nint 3 < r, so 4.
        assert_eq!(Att.distance((0.0, 0.0), (10.0, 0.0)), 4.0);
        // ATT exact: r = sqrt(90 / 10) = 3.
        assert_eq!(Att.distance((0.0, 0.0), (3.0, 9.0)), 3.0);
        // GEO: one degree of longitude on the equator, 6378.388 · π/180 = 111.3 km, + 1
        // truncated.
        assert_eq!(Geo.distance((0.0, 0.0), (0.0, 1.0)), 112.0);
        // DDD.MM: 0.30 is 30 minutes, half a degree.
        let half = Geo.distance((0.0, 0.0), (0.0, 0.30));
        assert_eq!(half, (6378.388 * TSPLIB_PI / 360.0 + 1.0_f64).trunc());
        assert_eq!(Man2d.distance((0.0, 0.0), (1.2, 2.4)), 4.0);
        assert_eq!(Max2d.distance((0.0, 0.0), (1.2, 2.6)), 3.0);
    }

    const SMALL: &str = "NAME : tiny\nTYPE : OP\nDIMENSION : 3\nCOST_LIMIT : 10\n\
        EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 3 4\n3 6 8\n\
        NODE_SCORE_SECTION\n1 0\n2 5\n3 7\nDEPOT_SECTION\n1\n-1\nEOF\n";

    #[test]
    fn a_small_oplib_file_reads() {
        assert_eq!(detect(SMALL, Some("oplib")), Format::Oplib);
        let i = parse_oplib(SMALL).unwrap();
        assert_eq!(i.name.as_deref(), Some("tiny"));
        let f = &i.file;
        assert_eq!((f.start, f.destination, f.budget_s), (1, 1, 10.0));
        assert!(f.nodes[0].task.is_none(), "score 0 is no task");
        assert_eq!(f.nodes[2].task.as_ref().unwrap().value, Some(7.0));
        let d: Vec<f64> = f.edges.iter().map(|e| e.distance_m.unwrap()).collect();
        assert_eq!(d, vec![5.0, 10.0, 5.0]);
    }

    #[test]
    fn oplib_errors_name_what_is_wrong() {
        let cases = [
            (SMALL.replace("TYPE : OP", "TYPE : TSP"), "TYPE : TSP"),
            (SMALL.replace("COST_LIMIT : 10\n", ""), "no COST_LIMIT"),
            (
                SMALL.replace("COST_LIMIT : 10", "COST_LIMIT : -3"),
                "COST_LIMIT = -3",
            ),
            (
                SMALL.replace("EUC_2D", "EUC_3D"),
                "EDGE_WEIGHT_TYPE = EUC_3D",
            ),
            (
                SMALL.replace("DIMENSION : 3", "DIMENSION : 4"),
                "DIMENSION says 4",
            ),
            (
                SMALL.replace("2 3 4", "2 3 x"),
                "line 8: `x` is not a number",
            ),
            (
                SMALL.replace("2 3 4", "2 3"),
                "line 8: `2 3`: a coordinate line",
            ),
            (SMALL.replace("3 7\n", "3 -7\n"), "score -7"),
            (SMALL.replace("3 7\n", "4 7\n"), "unknown node 4"),
            (
                SMALL.replace("DEPOT_SECTION\n1", "DEPOT_SECTION\n9"),
                "unknown node 9",
            ),
            (SMALL.replace("NAME", "COLOUR"), "unknown keyword `COLOUR`"),
            (
                SMALL.replace("NODE_COORD_SECTION", "EDGE_WEIGHT_SECTION"),
                "EDGE_WEIGHT_SECTION given, but EDGE_WEIGHT_TYPE is not EXPLICIT",
            ),
            (
                SMALL.replace("NODE_COORD_SECTION", "FIXED_EDGES_SECTION"),
                "FIXED_EDGES_SECTION is not supported",
            ),
        ];
        for (text, want) in cases {
            let e = parse_oplib(&text).unwrap_err();
            assert!(e.contains(want), "{want:?} not in {e:?}");
        }
    }

    /// SMALL's three nodes (distances 1–2: 5, 1–3: 10, 2–3: 5) as an EXPLICIT matrix in
    /// `format`, written as `values`, with optional extra header lines.
    fn explicit(format: &str, values: &str, extra: &str) -> String {
        format!(
            "NAME : tiny\nTYPE : OP\nDIMENSION : 3\nTSPSOL : 20\nCOST_LIMIT : 10\n\
             EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : {format}\n{extra}\
             EDGE_WEIGHT_SECTION\n{values}\nNODE_SCORE_SECTION\n1 0\n2 5\n3 7\n\
             DEPOT_SECTION\n1\n-1\nEOF\n"
        )
    }

    #[test]
    fn explicit_matrices_read_in_every_format() {
        let small = parse_oplib(SMALL).unwrap().file;
        let dist = |f: &NetworkFile| -> Vec<f64> {
            f.edges.iter().map(|e| e.distance_m.unwrap()).collect()
        };
        for (format, values) in [
            ("FULL_MATRIX", "0 5 10\n5 0 5\n10 5 0"),
            ("UPPER_ROW", "5 10\n5"),
            ("LOWER_COL", "5 10 5"),
            ("LOWER_ROW", "5\n10 5"),
            ("UPPER_COL", "5 10\n5"),
            ("UPPER_DIAG_ROW", "0 5 10\n0 5\n0"),
            ("LOWER_DIAG_ROW", "0\n5 0\n10 5 0"),
            ("UPPER_DIAG_COL", "0 5 0 10 5 0"),
            ("LOWER_DIAG_COL", "0 5 10 0 5 0"),
        ] {
            let f = parse_oplib(&explicit(format, values, "")).unwrap().file;
            assert_eq!(dist(&f), dist(&small), "{format}");
            let ids: Vec<i64> = f.nodes.iter().map(|n| n.id).collect();
            assert_eq!(ids, vec![1, 2, 3], "{format}");
            assert_eq!(f.nodes[2].task.as_ref().unwrap().value, Some(7.0));
        }
        // Display data places the nodes; without it they lie on a circle, all apart.
        let shown = explicit(
            "UPPER_ROW",
            "5 10 5",
            "DISPLAY_DATA_TYPE : TWOD_DISPLAY\nDISPLAY_DATA_SECTION\n1 0 0\n2 3 4\n3 6 8\n",
        );
        let f = parse_oplib(&shown).unwrap().file;
        assert_eq!((f.nodes[1].x, f.nodes[1].y), (3.0, 4.0));
        let f = parse_oplib(&explicit("UPPER_ROW", "5 10 5", ""))
            .unwrap()
            .file;
        for a in 0..3 {
            for b in a + 1..3 {
                let (p, q) = (&f.nodes[a], &f.nodes[b]);
                assert!((p.x - q.x).hypot(p.y - q.y) > 1.0, "nodes {a} and {b}");
            }
        }
    }

    #[test]
    fn explicit_matrix_errors_name_what_is_wrong() {
        for (text, want) in [
            (
                explicit("FULL_MATRIX", "0 5 10\n5 0 5\n10 6 0", ""),
                "nodes 2 and 3 are 5 apart one way and 6 the other",
            ),
            (
                explicit("UPPER_ROW", "5 10", ""),
                "EDGE_WEIGHT_SECTION has 2 values; its EDGE_WEIGHT_FORMAT for DIMENSION 3 needs 3",
            ),
            (
                explicit("UPPER_ROW", "5 -10 5", ""),
                "distance -10 between nodes 1 and 3",
            ),
            (explicit("UPPER_ROW", "5 x 5", ""), "`x` is not a number"),
            (
                explicit("TRIANGLE", "5 10 5", ""),
                "EDGE_WEIGHT_FORMAT = TRIANGLE",
            ),
            (
                explicit("UPPER_ROW", "5 10 5", "").replace("EDGE_WEIGHT_FORMAT : UPPER_ROW\n", ""),
                "EXPLICIT without EDGE_WEIGHT_FORMAT",
            ),
            (
                explicit(
                    "UPPER_ROW",
                    "5 10 5",
                    "DISPLAY_DATA_SECTION\n1 0 0\n2 3 4\n",
                ),
                "DISPLAY_DATA_SECTION has 2 nodes, DIMENSION says 3",
            ),
        ] {
            let e = parse_oplib(&text).unwrap_err();
            assert!(e.contains(want), "{want:?} not in {e:?}");
        }
    }

    #[test]
    fn tsiligirides_files_read_and_errors_name_the_line() {
        let t = "15 1\n0 0 0\n10 0 0\n3 4 12\n";
        assert_eq!(detect(t, Some("txt")), Format::Tsiligirides);
        let i = parse_tsiligirides(t).unwrap();
        assert_eq!((i.file.start, i.file.destination), (0, 1));
        assert_eq!(i.file.budget_s, 15.0);
        assert_eq!(i.file.nodes[2].task.as_ref().unwrap().value, Some(12.0));
        assert!(i.file.complete);
        for (text, want) in [
            ("15 2\n0 0 0\n1 0 0\n", "P = 2 paths"),
            ("0 1\n0 0 0\n1 0 0\n", "T_max = 0"),
            ("15 1\n0 0 0\n", "1 point(s)"),
            ("15 1\n0 0 0\n1 0\n", "line 3: a point is `x y score`"),
            ("15 1\n0 0 0\n1 0 nan\n", "line 3: `nan` is not a number"),
        ] {
            let e = parse_tsiligirides(text).unwrap_err();
            assert!(e.contains(want), "{want:?} not in {e:?}");
        }
    }

    #[test]
    fn detection_by_content() {
        assert_eq!(detect("  {\"speed_mps\": 1}", None), Format::Json);
        assert_eq!(detect("[1, 2]", None), Format::Json);
        assert_eq!(detect("speed_mps = 1\n", Some("toml")), Format::Toml);
        assert_eq!(detect("NAME : x\n", Some("json")), Format::Json);
        assert_eq!(detect("NAME : x\n", None), Format::Oplib);
        assert_eq!(detect("20 1\n1 2 3\n", Some("TXT")), Format::Tsiligirides);
    }
}
