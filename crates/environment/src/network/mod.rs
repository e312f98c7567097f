//! The waypoint network and its tasks (thesis §3.2, SPEC §2.4 and §6): the file format, its
//! validation, edge quantities (3-3) and shortest times.

pub mod formats;
mod generate;

pub use formats::Format;
pub use generate::{NetworkConfig, generate};

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::Vec3;
use crate::error::{EnvError, Result};
use crate::map::{CellMask, TerrainMap};

fn one() -> f64 {
    1.0
}

/// Largest node coordinate a network file may give, metres (a thousand times the Earth's
/// circumference: beyond it squared distances leave the floating-point range).
pub const MAX_COORDINATE_M: f64 = 1e9;

fn is_false(b: &bool) -> bool {
    !*b
}

/// A task as written in a network file: `priority` and `risk` (weight by SPEC §2.4) or an
/// explicit `value`, and an optional `duration_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct TaskRecord {
    /// Priority ρ (thesis: U(1, 10)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub priority: Option<f64>,
    /// Risk ξ in percent (thesis: U(0, 100)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub risk: Option<f64>,
    /// Explicit value (weight), e.g. an orienteering prize.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Completion time δ, seconds (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

/// A waypoint as written in a network file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeRecord {
    /// Unique integer id.
    pub id: i64,
    /// East, metres.
    pub x: f64,
    /// North, metres.
    pub y: f64,
    /// Depth, metres (positive down).
    #[serde(default)]
    pub z: f64,
    /// A node task, if any.
    #[serde(default)]
    pub task: Option<TaskRecord>,
}

/// An edge as written in a network file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeRecord {
    /// One end (node id).
    pub from: i64,
    /// Other end (node id).
    pub to: i64,
    /// Length in metres; the 3-D Euclidean distance of the ends when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_m: Option<f64>,
    /// An edge task, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<TaskRecord>,
}

/// The network file of SPEC §6 (JSON, or TOML with the same keys).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkFile {
    /// Vehicle speed |υ| through water, m/s, for `t_ij`.
    pub speed_mps: f64,
    /// Time budget `T_budget`, seconds.
    pub budget_s: f64,
    /// Start node id.
    pub start: i64,
    /// Destination node id (equal to `start` for a closed tour).
    pub destination: i64,
    /// Weight of an edge without a task (thesis: 1; orienteering: 0).
    #[serde(default = "one")]
    pub untasked_edge_weight: f64,
    /// Waypoints.
    pub nodes: Vec<NodeRecord>,
    /// Edges (may be omitted when `complete`).
    #[serde(default)]
    pub edges: Vec<EdgeRecord>,
    /// Every pair of nodes is an edge; listed edges then only add distances and tasks.
    #[serde(default, skip_serializing_if = "is_false")]
    pub complete: bool,
    /// The proven optimum of the max-weight objective, when known (benchmark instances carry
    /// it so that tests and studies read it from the instance itself).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proven_optimum: Option<f64>,
}

/// A validated task with its weight.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// As written in the file.
    pub record: TaskRecord,
    /// Completion time δ, seconds.
    pub duration_s: f64,
    /// Weight `w` (SPEC §2.4).
    pub weight: f64,
}

impl Task {
    /// Validates a task record; `what` names it in messages.
    pub fn from_record(record: &TaskRecord, what: &str) -> Result<Task> {
        let bad = |m: String| EnvError::Network(format!("{what}: {m}"));
        let duration_s = record.duration_s.unwrap_or(0.0);
        if !(duration_s.is_finite() && (0.0..=1e9).contains(&duration_s)) {
            return Err(bad(format!(
                "duration_s = {duration_s} (allowed: 0 to 1e9)"
            )));
        }
        let weight = match (record.value, record.priority, record.risk) {
            (Some(v), None, None) => {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(bad(format!("value = {v} (allowed: ≥ 0)")));
                }
                v
            }
            (None, Some(p), Some(r)) => {
                if !(p.is_finite() && p > 0.0) {
                    return Err(bad(format!("priority = {p} (allowed: > 0)")));
                }
                if !(r.is_finite() && (0.0..=100.0).contains(&r)) {
                    return Err(bad(format!("risk = {r} (allowed: [0, 100] percent)")));
                }
                task_weight(p, r)
            }
            (Some(_), _, _) => {
                return Err(bad(
                    "has both `value` and `priority`/`risk`; give one".into()
                ));
            }
            _ => return Err(bad("needs `priority` and `risk`, or `value`".into())),
        };
        Ok(Task {
            record: record.clone(),
            duration_s,
            weight,
        })
    }
}

/// Edge weight of a task, SPEC §2.4 decision on thesis eq. (3-3):
/// `w = max(1, ρ / max(ξ/100, 0.01))` with Φ3 = Φ4 = 1 (risk as a fraction, clamped).
pub fn task_weight(priority: f64, risk_percent: f64) -> f64 {
    (priority / (risk_percent / 100.0).max(0.01)).max(1.0)
}

/// A waypoint of a validated network.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoint {
    /// Id from the file.
    pub id: i64,
    /// Position (x east, y north, z depth), metres.
    pub position: Vec3,
    /// Node task.
    pub task: Option<Task>,
}

/// An undirected edge of a validated network with its quantities (3-3).
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// One end (node index).
    pub a: usize,
    /// Other end (node index).
    pub b: usize,
    /// Length `d_ij`, metres.
    pub distance_m: f64,
    /// Traversal time `t_ij = d_ij/|υ| + δ_ij`, seconds.
    pub time_s: f64,
    /// Weight `w_ij`.
    pub weight: f64,
    /// Edge task.
    pub task: Option<Task>,
    /// Whether the file listed this edge's length explicitly.
    pub explicit_distance: bool,
}

impl Edge {
    /// The end that is not `from`.
    #[inline]
    pub fn other(&self, from: usize) -> usize {
        if self.a == from { self.b } else { self.a }
    }
}

/// A validated, indexed waypoint network: nodes by index `0..n`, undirected edges with their
/// times and weights, adjacency lists.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// Vehicle speed through water, m/s.
    pub speed_mps: f64,
    /// Time budget, seconds.
    pub budget_s: f64,
    /// Start node index.
    pub start: usize,
    /// Destination node index.
    pub destination: usize,
    /// Weight of untasked edges.
    pub untasked_edge_weight: f64,
    /// Whether the file declared a complete graph.
    pub complete: bool,
    /// The proven max-weight optimum the file states, if any ([`NetworkFile::proven_optimum`]);
    /// cleared on every derived network (a re-routing sub-network has another optimum).
    pub proven_optimum: Option<f64>,
    nodes: Vec<Waypoint>,
    edges: Vec<Edge>,
    adjacency: Vec<Vec<(usize, usize)>>,
    edge_of: HashMap<(usize, usize), usize>,
    removed: Vec<bool>,
}

impl Network {
    /// Validates a network file: positive speed and budget, unique node ids, known start,
    /// destination and edge ends, no self-loops or duplicate edges, valid tasks.
    pub fn from_file(file: &NetworkFile) -> Result<Network> {
        let err = |m: String| Err(EnvError::Network(m));
        if !(file.speed_mps.is_finite() && file.speed_mps > 0.0) {
            return err(format!("speed_mps = {} (allowed: > 0)", file.speed_mps));
        }
        if !(file.budget_s.is_finite() && file.budget_s > 0.0) {
            return err(format!("budget_s = {} (allowed: > 0)", file.budget_s));
        }
        if !(file.untasked_edge_weight.is_finite() && file.untasked_edge_weight >= 0.0) {
            return err(format!(
                "untasked_edge_weight = {} (allowed: ≥ 0)",
                file.untasked_edge_weight
            ));
        }
        if let Some(o) = file.proven_optimum {
            if !(o.is_finite() && o >= 0.0) {
                return err(format!("proven_optimum = {o} (allowed: finite, ≥ 0)"));
            }
        }
        if file.nodes.is_empty() {
            return err("no nodes".into());
        }
        let mut index: HashMap<i64, usize> = HashMap::with_capacity(file.nodes.len());
        let mut nodes = Vec::with_capacity(file.nodes.len());
        for (i, n) in file.nodes.iter().enumerate() {
            if index.insert(n.id, i).is_some() {
                return err(format!("duplicate node id {}", n.id));
            }
            if !(n.x.is_finite() && n.y.is_finite() && n.z.is_finite()) {
                return err(format!("node {}: non-finite coordinates", n.id));
            }
            if [n.x, n.y, n.z].iter().any(|c| c.abs() > MAX_COORDINATE_M) {
                return err(format!(
                    "node {}: coordinates ({}, {}, {}) beyond ±{MAX_COORDINATE_M:e} m",
                    n.id, n.x, n.y, n.z
                ));
            }
            let task = n
                .task
                .as_ref()
                .map(|t| Task::from_record(t, &format!("node {} task", n.id)))
                .transpose()?;
            nodes.push(Waypoint {
                id: n.id,
                position: Vec3::new(n.x, n.y, n.z),
                task,
            });
        }
        let start = *index.get(&file.start).ok_or_else(|| {
            EnvError::Network(format!("start id {} is not a node id", file.start))
        })?;
        let destination = *index.get(&file.destination).ok_or_else(|| {
            EnvError::Network(format!(
                "destination id {} is not a node id",
                file.destination
            ))
        })?;
        let mut net = Network {
            speed_mps: file.speed_mps,
            budget_s: file.budget_s,
            start,
            destination,
            untasked_edge_weight: file.untasked_edge_weight,
            complete: file.complete,
            proven_optimum: file.proven_optimum,
            adjacency: vec![Vec::new(); nodes.len()],
            nodes,
            edges: Vec::new(),
            edge_of: HashMap::new(),
            removed: Vec::new(),
        };
        for (k, e) in file.edges.iter().enumerate() {
            let what = format!("edge {k} ({} – {})", e.from, e.to);
            let a = *index
                .get(&e.from)
                .ok_or_else(|| EnvError::Network(format!("{what}: unknown node id {}", e.from)))?;
            let b = *index
                .get(&e.to)
                .ok_or_else(|| EnvError::Network(format!("{what}: unknown node id {}", e.to)))?;
            if a == b {
                return err(format!("{what}: an edge needs two different nodes"));
            }
            if net.edge_of.contains_key(&(a.min(b), a.max(b))) {
                return err(format!("{what}: duplicate edge"));
            }
            if let Some(d) = e.distance_m {
                if !(d.is_finite() && d >= 0.0) {
                    return err(format!("{what}: distance_m = {d} (allowed: ≥ 0)"));
                }
            }
            let task = e
                .task
                .as_ref()
                .map(|t| Task::from_record(t, &format!("{what} task")))
                .transpose()?;
            net.push_edge(a, b, e.distance_m, task);
        }
        if file.complete {
            for a in 0..net.nodes.len() {
                for b in a + 1..net.nodes.len() {
                    if !net.edge_of.contains_key(&(a, b)) {
                        net.push_edge(a, b, None, None);
                    }
                }
            }
        }
        // A speed, length or duration at the edge of the floating-point range can still make
        // a traversal time infinite.
        if let Some(e) = net.edges.iter().find(|e| !e.time_s.is_finite()) {
            return err(format!(
                "edge {} – {}: traversal time {} s from {} m at {} m/s (values too large)",
                net.nodes[e.a].id, net.nodes[e.b].id, e.time_s, e.distance_m, net.speed_mps
            ));
        }
        Ok(net)
    }

    fn push_edge(&mut self, a: usize, b: usize, distance: Option<f64>, task: Option<Task>) {
        let distance_m =
            distance.unwrap_or_else(|| (self.nodes[a].position - self.nodes[b].position).norm());
        let duration = task.as_ref().map_or(0.0, |t| t.duration_s);
        let weight = task
            .as_ref()
            .map_or(self.untasked_edge_weight, |t| t.weight);
        let k = self.edges.len();
        self.edges.push(Edge {
            a,
            b,
            distance_m,
            time_s: distance_m / self.speed_mps + duration,
            weight,
            task,
            explicit_distance: distance.is_some(),
        });
        self.adjacency[a].push((b, k));
        self.adjacency[b].push((a, k));
        self.edge_of.insert((a.min(b), a.max(b)), k);
        self.removed.push(false);
    }

    /// The file form of this network (edge lengths written only where the source gave them).
    pub fn to_file(&self) -> NetworkFile {
        let task_record = |t: &Option<Task>| t.as_ref().map(|t| t.record.clone());
        NetworkFile {
            speed_mps: self.speed_mps,
            budget_s: self.budget_s,
            start: self.nodes[self.start].id,
            destination: self.nodes[self.destination].id,
            untasked_edge_weight: self.untasked_edge_weight,
            nodes: self
                .nodes
                .iter()
                .map(|n| NodeRecord {
                    id: n.id,
                    x: n.position.x,
                    y: n.position.y,
                    z: n.position.z,
                    task: task_record(&n.task),
                })
                .collect(),
            edges: self
                .active_edges()
                .map(|(_, e)| e)
                .filter(|e| !self.complete || e.task.is_some() || e.explicit_distance)
                .map(|e| EdgeRecord {
                    from: self.nodes[e.a].id,
                    to: self.nodes[e.b].id,
                    distance_m: e.explicit_distance.then_some(e.distance_m),
                    task: task_record(&e.task),
                })
                .collect(),
            complete: self.complete,
            proven_optimum: self.proven_optimum,
        }
    }

    /// Reads and validates a network file: the native JSON (TOML with a `.toml` extension) or a
    /// standard orienteering instance, detected by content ([`formats::detect`]: OPLib/TSPLIB,
    /// Tsiligirides/Chao).
    pub fn read(path: &Path) -> Result<Network> {
        Ok(Self::read_with_format(path)?.0)
    }

    /// [`read`](Self::read), also saying which format the file was in.
    pub fn read_with_format(path: &Path) -> Result<(Network, Format)> {
        let text = std::fs::read_to_string(path).map_err(|source| EnvError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let format = formats::detect(&text, path.extension().and_then(|e| e.to_str()));
        let parse_err = |message: String| EnvError::Parse {
            path: format!("{} ({})", path.display(), format.name()),
            message,
        };
        let file: NetworkFile = match format {
            Format::Toml => toml::from_str(&text).map_err(|e| parse_err(e.to_string()))?,
            Format::Json => serde_json::from_str(&text).map_err(|e| parse_err(e.to_string()))?,
            Format::Oplib => formats::parse_oplib(&text).map_err(parse_err)?.file,
            Format::Tsiligirides => formats::parse_tsiligirides(&text).map_err(parse_err)?.file,
        };
        let net = Network::from_file(&file).map_err(|e| match e {
            EnvError::Network(m) => EnvError::Network(format!("{}: {m}", path.display())),
            other => other,
        })?;
        Ok((net, format))
    }

    /// The network as pretty JSON text.
    pub fn to_json(&self) -> String {
        // Serialising plain data structs to a string cannot fail.
        serde_json::to_string_pretty(&self.to_file()).unwrap_or_default()
    }

    /// Number of waypoints.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }
    /// Waypoints, by index.
    pub fn nodes(&self) -> &[Waypoint] {
        &self.nodes
    }
    /// Waypoint `i`.
    pub fn node(&self, i: usize) -> &Waypoint {
        &self.nodes[i]
    }
    /// Edges, by index.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }
    /// Edge `k`.
    pub fn edge(&self, k: usize) -> &Edge {
        &self.edges[k]
    }
    /// `(neighbour, edge index)` pairs of node `i`.
    pub fn neighbours(&self, i: usize) -> &[(usize, usize)] {
        &self.adjacency[i]
    }
    /// The edge between `a` and `b`, if there is one.
    #[inline]
    pub fn edge_between(&self, a: usize, b: usize) -> Option<usize> {
        self.edge_of.get(&(a.min(b), a.max(b))).copied()
    }
    /// Index of the node with file id `id`.
    pub fn index_of(&self, id: i64) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }
    /// Whether start and destination coincide (a closed tour).
    pub fn is_closed_tour(&self) -> bool {
        self.start == self.destination
    }
    /// Time spent at node `i` (its task's duration, 0 without a task).
    #[inline]
    pub fn node_time(&self, i: usize) -> f64 {
        self.nodes[i].task.as_ref().map_or(0.0, |t| t.duration_s)
    }
    /// Time spent on edge `k`'s task (its duration, 0 without a task; part of `t_ij`).
    #[inline]
    pub fn edge_task_time(&self, k: usize) -> f64 {
        self.edges[k].task.as_ref().map_or(0.0, |t| t.duration_s)
    }
    /// Weight collected at node `i` (0 without a task).
    #[inline]
    pub fn node_weight(&self, i: usize) -> f64 {
        self.nodes[i].task.as_ref().map_or(0.0, |t| t.weight)
    }
    /// Number of tasks (edge and node).
    pub fn task_count(&self) -> usize {
        self.active_edges()
            .filter(|(_, e)| e.task.is_some())
            .count()
            + self.nodes.iter().filter(|n| n.task.is_some()).count()
    }

    /// A copy whose vehicle speed is `speed_mps`: every edge time `t_ij` recomputed (the
    /// Synchron's expectations after a speed drop).
    pub fn with_speed(&self, speed_mps: f64) -> Network {
        let mut net = self.clone();
        net.speed_mps = speed_mps;
        for e in &mut net.edges {
            let duration = e.task.as_ref().map_or(0.0, |t| t.duration_s);
            e.time_s = e.distance_m / speed_mps + duration;
        }
        net
    }

    /// A copy where edge `k`'s traversal time `t_ij` is `time_s` for every `(k, time_s)` of
    /// `times` (an index out of range or a time that is not finite and positive is left out):
    /// the Synchron's times learned from the path planner (SPEC 5-2's feedback).
    pub fn with_edge_times(&self, times: &[(usize, f64)]) -> Network {
        let mut net = self.clone();
        for &(k, t) in times {
            if let Some(e) = net.edges.get_mut(k)
                && t.is_finite()
                && t > 0.0
            {
                e.time_s = t;
            }
        }
        if !times.is_empty() {
            net.proven_optimum = None;
        }
        net
    }

    /// A copy with a new start, budget and some edges removed (the Synchron's re-routing,
    /// thesis §5.4.1). Node and edge indices stay those of `self`; removed edges keep their
    /// slot in [`edges`](Self::edges) but leave the adjacency lists, so no search can use them
    /// (see [`is_removed`](Self::is_removed)).
    pub fn with_start_budget_removed(
        &self,
        start: usize,
        budget_s: f64,
        removed: &[usize],
    ) -> Network {
        let mut net = self.clone();
        net.start = start;
        net.budget_s = budget_s;
        net.complete = false;
        net.proven_optimum = None;
        for &k in removed {
            if k < net.edges.len() && !net.removed[k] {
                net.removed[k] = true;
                let e = &net.edges[k];
                let (a, b) = (e.a, e.b);
                net.adjacency[a].retain(|&(_, j)| j != k);
                net.adjacency[b].retain(|&(_, j)| j != k);
                net.edge_of.remove(&(a.min(b), a.max(b)));
            }
        }
        net
    }

    /// A copy where the node tasks of `done` are completed: they neither take time nor add
    /// weight any more (a re-plan must not collect a task twice).
    pub fn with_node_tasks_done(mut self, done: &[usize]) -> Network {
        if !done.is_empty() {
            self.proven_optimum = None;
        }
        for &v in done {
            if let Some(n) = self.nodes.get_mut(v) {
                n.task = None;
            }
        }
        self
    }

    /// Whether edge `k` was removed by [`with_start_budget_removed`](Self::with_start_budget_removed).
    pub fn is_removed(&self, k: usize) -> bool {
        self.removed[k]
    }

    /// The bridges among the active edges (edge indices, increasing): the edges whose loss
    /// would split the network, e.g. the only way to the destination.
    pub fn bridges(&self) -> Vec<usize> {
        let active: Vec<(usize, (usize, usize))> = self
            .active_edges()
            .map(|(k, e)| (k, (e.a.min(e.b), e.a.max(e.b))))
            .collect();
        let pairs: Vec<(usize, usize)> = active.iter().map(|(_, p)| *p).collect();
        let mut out: Vec<usize> = generate::bridges(self.node_count(), &pairs)
            .into_iter()
            .filter_map(|p| active.iter().find(|(_, q)| *q == p).map(|(k, _)| *k))
            .collect();
        out.sort_unstable();
        out
    }

    /// The edges that are still usable, with their indices.
    pub fn active_edges(&self) -> impl Iterator<Item = (usize, &Edge)> {
        self.edges
            .iter()
            .enumerate()
            .filter(|(k, _)| !self.removed[*k])
    }

    /// Shortest times from every node to `target` (Dijkstra), counting the edge times and the
    /// durations of the nodes entered after the first — `dist[v]` is the time from arriving at
    /// `v` (its own task already done) to being at `target` with its task done. Nodes with
    /// `blocked(v)` are not passed through (the target never counts as blocked).
    pub fn shortest_times_to(&self, target: usize, blocked: impl Fn(usize) -> bool) -> Vec<f64> {
        self.times_to(target, blocked, |_| true)
    }

    /// The fastest time from `from` to `to` over the edges `usable(k)` allows, counting the
    /// edge times and the durations of the nodes entered (`to`'s included, `from`'s not) —
    /// [`shortest_times_to`](Self::shortest_times_to)'s time, over those edges; `INFINITY`
    /// when no such way exists.
    pub fn fastest_time_between(
        &self,
        from: usize,
        to: usize,
        usable: impl Fn(usize) -> bool,
    ) -> f64 {
        self.fastest_times_to(to, usable)[from]
    }

    /// [`fastest_time_between`](Self::fastest_time_between) from every node to `to` at once:
    /// one search over the edges `usable(k)` allows.
    pub fn fastest_times_to(&self, to: usize, usable: impl Fn(usize) -> bool) -> Vec<f64> {
        self.times_to(to, |_| false, usable)
    }

    /// Dijkstra from `target` backwards over the edges `usable(k)` allows and through the
    /// nodes not `blocked` (the target excepted): the times of
    /// [`shortest_times_to`](Self::shortest_times_to).
    fn times_to(
        &self,
        target: usize,
        blocked: impl Fn(usize) -> bool,
        usable: impl Fn(usize) -> bool,
    ) -> Vec<f64> {
        let n = self.nodes.len();
        let mut dist = vec![f64::INFINITY; n];
        let mut heap = BinaryHeap::new();
        dist[target] = 0.0;
        heap.push(HeapItem(0.0, target));
        while let Some(HeapItem(d, u)) = heap.pop() {
            if d > dist[u] {
                continue;
            }
            // Moving v → u costs edge time + node time of u.
            for &(v, k) in &self.adjacency[u] {
                if (v != target && blocked(v)) || !usable(k) {
                    continue;
                }
                let nd = d + self.edges[k].time_s + self.node_time(u);
                if nd < dist[v] {
                    dist[v] = nd;
                    heap.push(HeapItem(nd, v));
                }
            }
        }
        dist
    }

    /// Shortest route time from start to destination (node durations of start and
    /// destination included), `INFINITY` when they are not connected. For a closed tour this
    /// is 0 (the tour that never leaves).
    pub fn shortest_route_time(&self) -> f64 {
        if self.is_closed_tour() {
            return self.node_time(self.start);
        }
        self.node_time(self.start) + self.shortest_times_to(self.destination, |_| false)[self.start]
    }

    /// Checks that the destination can be reached from the start within the budget; the
    /// error states the shortest time when the budget is too small.
    pub fn check_mission(&self) -> Result<()> {
        let t = self.shortest_route_time();
        let (s, d) = (self.nodes[self.start].id, self.nodes[self.destination].id);
        if t.is_infinite() {
            return Err(EnvError::Network(format!(
                "destination {d} is not connected to start {s}"
            )));
        }
        if t > self.budget_s {
            return Err(EnvError::Network(format!(
                "budget {:.1} s is below the shortest start→destination time {t:.1} s (start {s}, destination {d})",
                self.budget_s
            )));
        }
        Ok(())
    }

    /// Checks the network against a map: every waypoint on free water and every edge with
    /// line of sight through cells that `mask` leaves free.
    pub fn check_on_map(&self, map: &TerrainMap, mask: &CellMask) -> Result<()> {
        for (i, n) in self.nodes.iter().enumerate() {
            if !map.is_free(n.position.x, n.position.y) {
                let role = if i == self.start {
                    "start waypoint"
                } else if i == self.destination {
                    "destination waypoint"
                } else {
                    "waypoint"
                };
                let place = if map.contains(n.position.x, n.position.y) {
                    "is on land"
                } else {
                    "is outside the map"
                };
                return Err(EnvError::Network(format!(
                    "{role} {} at ({:.1}, {:.1}) {place}",
                    n.id, n.position.x, n.position.y
                )));
            }
        }
        for (_, e) in self.active_edges() {
            let (pa, pb) = (self.nodes[e.a].position, self.nodes[e.b].position);
            if !mask.segment_clear((pa.x, pa.y), (pb.x, pb.y)) {
                return Err(EnvError::Network(format!(
                    "edge {} – {} crosses land (or passes closer to the coast than the clearance)",
                    self.nodes[e.a].id, self.nodes[e.b].id
                )));
            }
        }
        Ok(())
    }

    /// Whether the graph is connected.
    pub fn is_connected(&self) -> bool {
        let d = self.shortest_times_to(0, |_| false);
        d.iter().all(|x| x.is_finite())
    }
}

#[derive(Debug, PartialEq)]
struct HeapItem(f64, usize);
impl Eq for HeapItem {}
impl PartialOrd for HeapItem {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for HeapItem {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on time, ties by index for determinism.
        other
            .0
            .total_cmp(&self.0)
            .then_with(|| other.1.cmp(&self.1))
    }
}

#[cfg(test)]
mod tests;
