//! The network generator of SPEC §2.4.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::{EdgeRecord, Network, NetworkFile, NodeRecord, TaskRecord};
use crate::check;
use crate::error::{ConfigError, EnvError, Result};
use crate::map::TerrainMap;
use crate::seeding::stream;

/// Settings of the waypoint/task network generator; defaults are the thesis's chapter-5 setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetworkConfig {
    /// Fewest waypoints (the count is uniform in `[waypoints_min, waypoints_max]`).
    pub waypoints_min: usize,
    /// Most waypoints.
    pub waypoints_max: usize,
    /// Neighbours per waypoint in the k-nearest-neighbour graph.
    pub neighbours: usize,
    /// Connect every pair with line of sight instead.
    pub complete: bool,
    /// Give every bridge (an edge whose loss would split the network, e.g. the only way to
    /// the destination) a second way round where the chart allows: the shortest
    /// line-of-sight pair joining its two sides is added as an edge.
    pub two_edge_connected: bool,
    /// Give every cut waypoint (a waypoint whose loss would split the network, e.g. the only
    /// gateway to the destination's part of the chart) a second way round where the chart
    /// allows: the shortest line-of-sight pair joining two of the parts it separates is added
    /// as an edge, until it separates none or no such pair is left.
    pub two_connected: bool,
    /// Number of edge tasks (thesis: 30 in chapter 3, 15 in chapter 5).
    pub tasks: usize,
    /// Number of node tasks ("sample at this point").
    pub node_tasks: usize,
    /// Priority range ρ (thesis: U(1, 10)).
    pub priority: [f64; 2],
    /// Risk range ξ in percent (thesis: U(0, 100)).
    pub risk_percent: [f64; 2],
    /// Completion-time range δ in seconds (thesis: U(20, 200)).
    pub duration_s: [f64; 2],
    /// Shallowest waypoint, metres.
    pub depth_min_m: f64,
    /// Deepest waypoint, metres.
    pub depth_max_m: f64,
    /// Vehicle speed through water written into the network, m/s.
    pub speed_mps: f64,
    /// Mission time budget written into the network, seconds.
    pub budget_s: f64,
    /// Weight of edges without a task (thesis: 1).
    pub untasked_edge_weight: f64,
    /// Start and destination coincide (launch and recovery at the same point).
    pub closed_tour: bool,
    /// Smallest distance between two waypoints, metres.
    pub min_separation_m: f64,
    /// Distance waypoints keep from the coast, metres.
    pub coast_clearance_m: f64,
    /// Distance an edge's straight line keeps from the coast, metres.
    pub edge_clearance_m: f64,
    /// The destination's shortest time from the start is at most this fraction of the budget.
    pub destination_max_fraction: f64,
    /// Restrict waypoints to `[x_min, y_min, x_max, y_max]` (metres); the whole map when absent.
    pub region: Option<[f64; 4]>,
    /// Use this network file (SPEC §6, relative to the config file) instead of generating one;
    /// the other keys of the table are then ignored.
    pub file: Option<String>,
}

impl Default for NetworkConfig {
    fn default() -> Self {
        Self {
            waypoints_min: 30,
            waypoints_max: 50,
            neighbours: 4,
            complete: false,
            two_edge_connected: true,
            two_connected: true,
            tasks: 15,
            node_tasks: 0,
            priority: [1.0, 10.0],
            risk_percent: [0.0, 100.0],
            duration_s: [20.0, 200.0],
            depth_min_m: 0.0,
            depth_max_m: 100.0,
            speed_mps: 2.5,
            budget_s: 7200.0,
            untasked_edge_weight: 1.0,
            closed_tour: false,
            min_separation_m: 150.0,
            coast_clearance_m: 50.0,
            edge_clearance_m: 20.0,
            destination_max_fraction: 0.5,
            region: None,
            file: None,
        }
    }
}

impl NetworkConfig {
    /// Checks every value; `prefix` is the dotted key of this table.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let k = |n: &str| format!("{prefix}.{n}");
        check::count_in_range(&k("waypoints_min"), self.waypoints_min, 2, 5000)?;
        check::count_in_range(
            &k("waypoints_max"),
            self.waypoints_max,
            self.waypoints_min,
            5000,
        )?;
        check::count_in_range(&k("neighbours"), self.neighbours, 1, 100)?;
        check::count_in_range(&k("tasks"), self.tasks, 0, 100_000)?;
        check::count_in_range(
            &k("node_tasks"),
            self.node_tasks,
            0,
            self.waypoints_min.saturating_sub(2),
        )?;
        for (name, r, lo, hi) in [
            ("priority", self.priority, 0.0, 1e6),
            ("risk_percent", self.risk_percent, 0.0, 100.0),
            ("duration_s", self.duration_s, 0.0, 1e6),
        ] {
            check::in_range(&format!("{}[0]", k(name)), r[0], lo, hi)?;
            check::in_range(&format!("{}[1]", k(name)), r[1], r[0], hi)?;
        }
        if self.priority[0] <= 0.0 {
            return Err(ConfigError::new(
                format!("{}[0]", k("priority")),
                self.priority[0],
                "> 0",
            ));
        }
        check::in_range(&k("depth_min_m"), self.depth_min_m, 0.0, 11_000.0)?;
        check::in_range(
            &k("depth_max_m"),
            self.depth_max_m,
            self.depth_min_m,
            11_000.0,
        )?;
        check::in_range_open_lo(&k("speed_mps"), self.speed_mps, 0.0, 50.0)?;
        check::in_range_open_lo(&k("budget_s"), self.budget_s, 0.0, 1e8)?;
        check::in_range(
            &k("untasked_edge_weight"),
            self.untasked_edge_weight,
            0.0,
            1e6,
        )?;
        check::in_range(&k("min_separation_m"), self.min_separation_m, 0.0, 1e5)?;
        check::in_range(&k("coast_clearance_m"), self.coast_clearance_m, 0.0, 1e4)?;
        check::in_range(&k("edge_clearance_m"), self.edge_clearance_m, 0.0, 1e4)?;
        check::in_range_open_lo(
            &k("destination_max_fraction"),
            self.destination_max_fraction,
            0.0,
            1.0,
        )?;
        if let Some([x0, y0, x1, y1]) = self.region {
            if !(x0.is_finite() && y0.is_finite() && x1 > x0 && y1 > y0) {
                return Err(ConfigError::new(
                    k("region"),
                    format!("[{x0}, {y0}, {x1}, {y1}]"),
                    "[x_min, y_min, x_max, y_max] with x_max > x_min, y_max > y_min",
                ));
            }
        }
        Ok(())
    }
}

/// Generates a network on `map` (SPEC §2.4): waypoints uniformly on open-water cells at least
/// `coast_clearance_m` from the coast and `min_separation_m` apart, depth uniform; edges of a
/// k-nearest-neighbour graph (or every pair) with line of sight over water that keeps
/// `edge_clearance_m` from the coast, made connected by the shortest such bridges (waypoints in
/// water that no bridge reaches are replaced); tasks on distinct random edges (and nodes);
/// start random, destination random among the waypoints reachable within
/// `destination_max_fraction` of the budget (the start itself for a closed tour).
pub fn generate(config: &NetworkConfig, map: &TerrainMap, seed: u64) -> Result<Network> {
    config.validate("network")?;
    let mut rng = stream(seed, "network", 0);
    let k =
        config.waypoints_min + rng.random_range(0..=config.waypoints_max - config.waypoints_min);
    let coast_d = map.coast_distance_m();
    let [rx0, ry0, rx1, ry1] = config
        .region
        .unwrap_or([0.0, 0.0, map.width_m(), map.height_m()]);
    let c = map.cell_m();
    let candidates: Vec<usize> = (0..map.nx() * map.ny())
        .filter(|&i| {
            let (ix, iy) = (i % map.nx(), i / map.nx());
            let (x, y) = ((ix as f64 + 0.5) * c, (iy as f64 + 0.5) * c);
            map.values()[i] >= 1.0
                && coast_d[i] >= config.coast_clearance_m
                && x >= rx0
                && x <= rx1
                && y >= ry0
                && y <= ry1
        })
        .collect();
    if candidates.is_empty() {
        return Err(EnvError::NoWater(format!(
            "no open-water cell at least {} m from the coast{} to place waypoints on",
            config.coast_clearance_m,
            if config.region.is_some() {
                " inside network.region"
            } else {
                ""
            }
        )));
    }
    let mask = map.coast_mask(config.edge_clearance_m);
    let los = |a: &[f64; 3], b: &[f64; 3]| mask.segment_clear((a[0], a[1]), (b[0], b[1]));
    let mut points: Vec<[f64; 3]> = Vec::with_capacity(k);
    let place = |points: &mut Vec<[f64; 3]>, rng: &mut crate::seeding::SimRng, want: usize| {
        let mut tries = 0;
        while points.len() < want && tries < 500 * want {
            tries += 1;
            let cell = candidates[rng.random_range(0..candidates.len())];
            let (ix, iy) = (cell % map.nx(), cell / map.nx());
            // On the centimetre grid the network file is written on, inside the cell: a point
            // drawn in the last 5 mm of the map's last row was written 1 cm outside the map
            // (Monte Carlo world 6420 of master seed 2 was refused as "outside the map").
            let x = in_cell_cm(ix, rng.random::<f64>(), c);
            let y = in_cell_cm(iy, rng.random::<f64>(), c);
            let z = config.depth_min_m
                + rng.random::<f64>() * (config.depth_max_m - config.depth_min_m);
            let sep2 = config.min_separation_m * config.min_separation_m;
            if points
                .iter()
                .all(|p| (p[0] - x).powi(2) + (p[1] - y).powi(2) >= sep2)
            {
                points.push([x, y, z]);
            }
        }
    };
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for round in 0..20 {
        place(&mut points, &mut rng, k);
        if points.len() < k {
            return Err(EnvError::Generation(format!(
                "placed only {} of {k} waypoints {} m apart on the available water",
                points.len(),
                config.min_separation_m
            )));
        }
        edges = build_edges(&points, config, &los);
        let comp = components(points.len(), &edges);
        let mut sizes = vec![0usize; points.len()];
        for &c in &comp {
            sizes[c] += 1;
        }
        let largest = (0..points.len())
            .max_by_key(|&c| (sizes[c], std::cmp::Reverse(c)))
            .unwrap_or(0);
        if sizes[largest] == points.len() {
            break;
        }
        if round == 19 {
            return Err(EnvError::Generation(format!(
                "could not connect {k} waypoints with line of sight over water (the water is fragmented)"
            )));
        }
        // Replace the waypoints that no line of sight links to the main body of water.
        points = points
            .iter()
            .zip(&comp)
            .filter(|(_, c)| **c == largest)
            .map(|(p, _)| *p)
            .collect();
    }
    let n = points.len();
    if config.tasks > edges.len() {
        return Err(EnvError::Generation(format!(
            "{} tasks asked for but the network has only {} edges",
            config.tasks,
            edges.len()
        )));
    }
    // Start and destination.
    let provisional = to_network(config, &points, &edges, 0, 0, &[], &[])?;
    let start = rng.random_range(0..n);
    let destination = if config.closed_tour {
        start
    } else {
        let times = provisional.shortest_times_to(start, |_| false);
        let limit = config.destination_max_fraction * config.budget_s;
        let eligible: Vec<usize> = (0..n)
            .filter(|&v| v != start && times[v] <= limit)
            .collect();
        if eligible.is_empty() {
            return Err(EnvError::Generation(format!(
                "no destination within {:.0} s of the start; raise network.budget_s or network.destination_max_fraction",
                limit
            )));
        }
        eligible[rng.random_range(0..eligible.len())]
    };
    let draw =
        |rng: &mut crate::seeding::SimRng, r: [f64; 2]| r[0] + rng.random::<f64>() * (r[1] - r[0]);
    let mut edge_order: Vec<usize> = (0..edges.len()).collect();
    shuffle(&mut edge_order, &mut rng);
    let edge_tasks: Vec<(usize, TaskRecord)> = edge_order[..config.tasks]
        .iter()
        .map(|&e| {
            (
                e,
                TaskRecord {
                    priority: Some(draw(&mut rng, config.priority)),
                    risk: Some(draw(&mut rng, config.risk_percent)),
                    value: None,
                    duration_s: Some(draw(&mut rng, config.duration_s)),
                },
            )
        })
        .collect();
    let mut node_order: Vec<usize> = (0..n).filter(|&v| v != start && v != destination).collect();
    shuffle(&mut node_order, &mut rng);
    let node_tasks: Vec<(usize, TaskRecord)> = node_order
        .iter()
        .take(config.node_tasks)
        .map(|&v| {
            (
                v,
                TaskRecord {
                    priority: Some(draw(&mut rng, config.priority)),
                    risk: Some(draw(&mut rng, config.risk_percent)),
                    value: None,
                    duration_s: Some(draw(&mut rng, config.duration_s)),
                },
            )
        })
        .collect();
    to_network(
        config,
        &points,
        &edges,
        start,
        destination,
        &edge_tasks,
        &node_tasks,
    )
}

fn build_edges(
    points: &[[f64; 3]],
    config: &NetworkConfig,
    los: &impl Fn(&[f64; 3], &[f64; 3]) -> bool,
) -> Vec<(usize, usize)> {
    let n = points.len();
    let d2 = |a: usize, b: usize| {
        (points[a][0] - points[b][0]).powi(2) + (points[a][1] - points[b][1]).powi(2)
    };
    let mut set = std::collections::BTreeSet::new();
    if config.complete {
        for a in 0..n {
            for b in a + 1..n {
                if los(&points[a], &points[b]) {
                    set.insert((a, b));
                }
            }
        }
    } else {
        for a in 0..n {
            let mut others: Vec<usize> = (0..n).filter(|&b| b != a).collect();
            others.sort_by(|&p, &q| d2(a, p).total_cmp(&d2(a, q)).then(p.cmp(&q)));
            let mut taken = 0;
            for b in others {
                if taken == config.neighbours {
                    break;
                }
                if los(&points[a], &points[b]) {
                    set.insert((a.min(b), a.max(b)));
                    taken += 1;
                }
            }
        }
    }
    // Bridge components with the shortest line-of-sight pairs (Kruskal over candidate pairs).
    let mut comp = components(n, &set.iter().copied().collect::<Vec<_>>());
    if comp.iter().any(|&c| c != comp[0]) {
        let mut pairs: Vec<(usize, usize)> = (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .collect();
        pairs.sort_by(|&(a, b), &(c, d)| d2(a, b).total_cmp(&d2(c, d)).then((a, b).cmp(&(c, d))));
        for (a, b) in pairs {
            if comp[a] != comp[b] && los(&points[a], &points[b]) {
                set.insert((a, b));
                let (from, to) = (comp[b], comp[a]);
                for c in comp.iter_mut() {
                    if *c == from {
                        *c = to;
                    }
                }
                if comp.iter().all(|&c| c == comp[0]) {
                    break;
                }
            }
        }
    }
    if config.two_edge_connected && !config.complete {
        augment_bridges(points, &mut set, los);
    }
    if config.two_connected && !config.complete {
        augment_cut_vertices(points, &mut set, los);
    }
    set.into_iter().collect()
}

/// The shortest of `pairs` (horizontal distance, ties by index) whose straight line `los`
/// clears.
fn shortest_visible(
    points: &[[f64; 3]],
    mut pairs: Vec<(usize, usize)>,
    los: &impl Fn(&[f64; 3], &[f64; 3]) -> bool,
) -> Option<(usize, usize)> {
    let d2 = |a: usize, b: usize| {
        (points[a][0] - points[b][0]).powi(2) + (points[a][1] - points[b][1]).powi(2)
    };
    pairs.sort_by(|&(a, b), &(c, d)| d2(a, b).total_cmp(&d2(c, d)).then((a, b).cmp(&(c, d))));
    pairs
        .into_iter()
        .find(|&(a, b)| los(&points[a], &points[b]))
}

/// Adds, for each cut vertex of the connected graph `set` in turn (lowest index first), the
/// shortest line-of-sight pair joining two of the parts its removal leaves, until it leaves
/// one part or no such pair remains (the chart's water allows no way round it).
fn augment_cut_vertices(
    points: &[[f64; 3]],
    set: &mut std::collections::BTreeSet<(usize, usize)>,
    los: &impl Fn(&[f64; 3], &[f64; 3]) -> bool,
) {
    let n = points.len();
    let mut hopeless: std::collections::BTreeSet<usize> = Default::default();
    loop {
        let edges: Vec<(usize, usize)> = set.iter().copied().collect();
        let cut = (0..n).filter(|v| !hopeless.contains(v)).find_map(|v| {
            let rest: Vec<(usize, usize)> = edges
                .iter()
                .copied()
                .filter(|&(a, b)| a != v && b != v)
                .collect();
            let part = components(n, &rest);
            let mut labels = (0..n).filter(|&x| x != v).map(|x| part[x]);
            let first = labels.next()?;
            labels.any(|l| l != first).then_some((v, part))
        });
        let Some((v, part)) = cut else {
            return;
        };
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for a in (0..n).filter(|&a| a != v) {
            for b in (a + 1..n).filter(|&b| b != v && part[a] != part[b]) {
                if !set.contains(&(a, b)) {
                    pairs.push((a, b));
                }
            }
        }
        match shortest_visible(points, pairs, los) {
            Some(p) => {
                set.insert(p);
            }
            None => {
                hopeless.insert(v);
            }
        }
    }
}

/// Adds, for each bridge of the connected graph `set` in turn, the shortest line-of-sight pair
/// joining the two sides it separates, until no bridge has such a pair (the chart's water
/// allows no second way round it).
fn augment_bridges(
    points: &[[f64; 3]],
    set: &mut std::collections::BTreeSet<(usize, usize)>,
    los: &impl Fn(&[f64; 3], &[f64; 3]) -> bool,
) {
    let n = points.len();
    // Bridges no pair can duplicate are remembered, so that each is tried once.
    let mut hopeless: std::collections::BTreeSet<(usize, usize)> = Default::default();
    loop {
        let edges: Vec<(usize, usize)> = set.iter().copied().collect();
        let Some(&(u, v)) = bridges(n, &edges).iter().find(|b| !hopeless.contains(b)) else {
            return;
        };
        let rest: Vec<(usize, usize)> = edges.iter().copied().filter(|&e| e != (u, v)).collect();
        let side = components(n, &rest);
        let pairs: Vec<(usize, usize)> = (0..n)
            .filter(|&a| side[a] == side[u])
            .flat_map(|a| {
                (0..n)
                    .filter(|&b| side[b] == side[v])
                    .map(move |b| (a.min(b), a.max(b)))
            })
            .filter(|p| *p != (u, v) && !set.contains(p))
            .collect();
        match shortest_visible(points, pairs, los) {
            Some(p) => {
                set.insert(p);
            }
            None => {
                hopeless.insert((u, v));
            }
        }
    }
}

/// The bridges of the undirected graph on `n` nodes with `edges` (each `(a, b)`, `a < b`),
/// in increasing order: an iterative depth-first search with low links.
pub(super) fn bridges(n: usize, edges: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut adj: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (k, &(a, b)) in edges.iter().enumerate() {
        adj[a].push((b, k));
        adj[b].push((a, k));
    }
    let (mut disc, mut low) = (vec![usize::MAX; n], vec![0usize; n]);
    let mut out = Vec::new();
    let mut time = 0;
    for root in 0..n {
        if disc[root] != usize::MAX {
            continue;
        }
        // (node, edge it was entered by, next adjacency index)
        let mut stack: Vec<(usize, usize, usize)> = vec![(root, usize::MAX, 0)];
        disc[root] = time;
        low[root] = time;
        time += 1;
        while let Some(&mut (x, via, ref mut next)) = stack.last_mut() {
            if *next < adj[x].len() {
                let (y, k) = adj[x][*next];
                *next += 1;
                if k == via {
                    continue;
                }
                if disc[y] == usize::MAX {
                    disc[y] = time;
                    low[y] = time;
                    time += 1;
                    stack.push((y, k, 0));
                } else {
                    low[x] = low[x].min(disc[y]);
                }
            } else {
                stack.pop();
                if let Some(&(p, _, _)) = stack.last() {
                    low[p] = low[p].min(low[x]);
                    if low[x] > disc[p] {
                        out.push(edges[via]);
                    }
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// Component label (smallest member index) of every node.
fn components(n: usize, edges: &[(usize, usize)]) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for &(a, b) in edges {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    (0..n).map(|x| find(&mut parent, x)).collect()
}

fn shuffle<T>(v: &mut [T], rng: &mut crate::seeding::SimRng) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

fn to_network(
    config: &NetworkConfig,
    points: &[[f64; 3]],
    edges: &[(usize, usize)],
    start: usize,
    destination: usize,
    edge_tasks: &[(usize, TaskRecord)],
    node_tasks: &[(usize, TaskRecord)],
) -> Result<Network> {
    let file = NetworkFile {
        speed_mps: config.speed_mps,
        budget_s: config.budget_s,
        start: start as i64,
        destination: destination as i64,
        untasked_edge_weight: config.untasked_edge_weight,
        nodes: points
            .iter()
            .enumerate()
            .map(|(i, p)| NodeRecord {
                id: i as i64,
                x: round_cm(p[0]),
                y: round_cm(p[1]),
                z: round_cm(p[2]),
                task: node_tasks
                    .iter()
                    .find(|(v, _)| *v == i)
                    .map(|(_, t)| round_task(t)),
            })
            .collect(),
        edges: edges
            .iter()
            .enumerate()
            .map(|(k, &(a, b))| EdgeRecord {
                from: a as i64,
                to: b as i64,
                distance_m: None,
                task: edge_tasks
                    .iter()
                    .find(|(e, _)| *e == k)
                    .map(|(_, t)| round_task(t)),
            })
            .collect(),
        complete: false,
        proven_optimum: None,
    };
    Network::from_file(&file)
}

/// Coordinates are written to the centimetre so that a file round trip is exact.
fn round_cm(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

/// The point a fraction `u ∈ [0, 1)` across cell `i` (of `c` metres), rounded to the centimetre
/// and kept inside the cell: `round_cm` of it is itself and lies in `[i c, (i + 1) c)` (cells
/// under 2 cm hold no such centimetre surely: there the point is not rounded).
pub(crate) fn in_cell_cm(i: usize, u: f64, c: f64) -> f64 {
    let (lo, hi) = (i as f64 * c, (i + 1) as f64 * c);
    if c < 0.02 {
        return lo + u * c;
    }
    let v = round_cm(lo + u * c);
    if v >= hi {
        round_cm(v - 0.01)
    } else if v < lo {
        round_cm(v + 0.01)
    } else {
        v
    }
}

fn round_task(t: &TaskRecord) -> TaskRecord {
    let r = |v: Option<f64>| v.map(|x| (x * 1000.0).round() / 1000.0);
    TaskRecord {
        priority: r(t.priority),
        risk: r(t.risk),
        value: r(t.value),
        duration_s: r(t.duration_s),
    }
}
